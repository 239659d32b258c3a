"""The demo's calibration configuration (mirrors demo/calibration/config.yml) and its board.

Pure Python; never imports rospy. ``demo_config()`` is the normalised (version 3) dict that
``config.load_config("demo/calibration/config.yml").data`` gives (a test checks the two agree),
so the dataset maker needs no YAML parsing.
"""
import copy
import os

from ..config import PATTERN_TYPES
from ..config.paths import find_package
from ..errors import AtomError
from ..geometry import Pattern
from .robot import ARM_JOINTS, JOINT_BIASES, JOINT_ORIGIN_ERRORS, SENSOR_FRAMES


def _package_root():
    """The folder holding demo/ and calibration/: the source tree this module runs from, else the
    package's installed share folder (an install space keeps the Python code elsewhere)."""
    here = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
    if os.path.isfile(os.path.join(here, "package.xml")):
        return here
    return find_package("atom_rviz_calibration") or here


ROOT = _package_root()
CONFIG_FILE = os.path.join(ROOT, "demo", "calibration", "config.yml")
NOMINAL_URDF = os.path.join(ROOT, "demo", "urdf", "demo_robot.urdf")
TRUE_URDF = os.path.join(ROOT, "demo", "urdf", "demo_robot_true.urdf")



class DemoError(AtomError, ValueError):
    """A demo option that is not accepted (the message names the option and the choices)."""


TOPICS = {"hand_camera": "/hand_camera/image_raw", "world_camera": "/world_camera/image_raw",
          "lidar3d": "/lidar3d/points", "lidar2d": "/lidar2d/scan", "rgbd_rgb": "/rgbd/rgb/image_raw",
          "rgbd_depth": "/rgbd/depth/image_raw"}
SENSOR_MODALITY = {"hand_camera": "rgb", "world_camera": "rgb", "lidar3d": "lidar3d", "lidar2d": "lidar2d",
                   "rgbd_rgb": "rgb", "rgbd_depth": "depth"}

PATTERN_1 = {"link": "pattern_link", "parent_link": "world", "fixed": False, "pattern_type": "charuco",
             "dictionary": "DICT_4X4_100", "mesh_file": None, "border_size": {"x": 0.08, "y": 0.08},
             "dimension": {"x": 11, "y": 8}, "size": 0.06, "inner_size": 0.045}


def demo_joints(biases=None, origin_errors=None):
    """``joints`` of the demo config: the parameters the true robot has wrong (default
    ``robot.JOINT_BIASES`` and ``robot.JOINT_ORIGIN_ERRORS``), in ATOM's parameter order."""
    biases = JOINT_BIASES if biases is None else biases
    origin_errors = JOINT_ORIGIN_ERRORS if origin_errors is None else origin_errors
    order = ("origin_x", "origin_y", "origin_z", "origin_roll", "origin_pitch", "origin_yaw", "position_bias")
    out = {}
    for name in ARM_JOINTS:
        params = list(origin_errors.get(name, {})) + (["position_bias"] if name in biases else [])
        if params:
            out[name] = {"params_to_calibrate": [p for p in order if p in params]}
    return out


def demo_config(pattern_type="charuco"):
    """The normalised demo config dict; ``pattern_type`` is ``"charuco"`` or ``"chessboard"``."""
    if pattern_type not in PATTERN_TYPES:
        raise DemoError(f"pattern_type: expected one of {', '.join(PATTERN_TYPES)}, got {pattern_type!r}")
    pattern = copy.deepcopy(PATTERN_1)
    pattern["pattern_type"] = pattern_type
    sensors = {name: {"link": link, "parent_link": parent, "child_link": child, "topic_name": TOPICS[name],
                      "modality": SENSOR_MODALITY[name], "throttle": 5.0}
               for name, (link, parent, child) in SENSOR_FRAMES.items()}
    return {"description_file": "package://atom_rviz_calibration/demo/urdf/demo_robot.urdf", "bag_file": None,
            "world_link": "world", "sensors": sensors, "additional_tfs": {}, "joints": demo_joints(),
            "calibration_patterns": {"pattern_1": pattern}, "anchored_sensor": None,
            "max_duration_between_msgs": 0.5, "package_name": "atom_rviz_calibration", "version": 3.0}


def demo_pattern(pattern_type="charuco"):
    """The demo board as a :class:`~atom_rviz_calibration.geometry.patterns.Pattern`."""
    return Pattern(demo_config(pattern_type)["calibration_patterns"]["pattern_1"], name="pattern_1")
