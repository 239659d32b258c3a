"""The demo robot: URDF generator (nominal and *true* descriptions) and sensor models.

Frames (fixed names, other modules code against them)::

    world -> base_link -> shoulder_link -> upper_arm_link -> forearm_link -> wrist_link -> ee_link
          ee_link -> hand_camera_link (hand_camera_joint, atomic) -> hand_camera_optical_frame
    world -> tripod_base -> tripod_top
          tripod_top -> world_camera_link (world_camera_joint, atomic) -> world_camera_optical_frame
          tripod_top -> lidar3d_base_link (lidar3d_joint, atomic) -> lidar3d (data frame)
    base_link -> lidar2d_link (lidar2d_joint, atomic; data frame)
    tripod_top -> rgbd_link (an RGB-D camera below the world camera)
          rgbd_link -> rgbd_rgb_link (rgbd_rgb_joint, atomic) -> rgbd_rgb_optical_frame
          rgbd_link -> rgbd_depth_link (rgbd_depth_joint, atomic) -> rgbd_depth_optical_frame

The *nominal* description is what the user believes; the *true* one differs at the six atomic
joints (the RGB-D camera's colour and depth sensors are two sensors), each by
``T_true = T_nominal @ offset`` with an offset of 2-5 cm and 2-5 degrees drawn from a seed (:func:`atomic_offsets`), and at the arm: ``wrist_joint``'s origin is off by
:data:`JOINT_ORIGIN_ERRORS`, and two joints really stand :data:`JOINT_BIASES` away from what their
encoders say (the simulator renders at the biased positions and publishes the encoders').
Pure Python; never imports rospy.
"""
import numpy as np

from ..geometry import invert, matrix_from_xyz_rpy, perturb, rpy_from_matrix, xyz_rpy_from_matrix
from ..geometry import Robot

HALF_PI = np.pi / 2

#: sensor name -> its atomic joint
ATOMIC_JOINTS = {"hand_camera": "hand_camera_joint", "world_camera": "world_camera_joint",
                 "lidar3d": "lidar3d_joint", "lidar2d": "lidar2d_joint",
                 "rgbd_rgb": "rgbd_rgb_joint", "rgbd_depth": "rgbd_depth_joint"}

#: sensor name -> (data frame, parent_link, child_link) as in demo/calibration/config.yml
SENSOR_FRAMES = {
    "hand_camera": ("hand_camera_optical_frame", "ee_link", "hand_camera_link"),
    "world_camera": ("world_camera_optical_frame", "tripod_top", "world_camera_link"),
    "lidar3d": ("lidar3d", "tripod_top", "lidar3d_base_link"),
    "lidar2d": ("lidar2d_link", "base_link", "lidar2d_link"),
    "rgbd_rgb": ("rgbd_rgb_optical_frame", "rgbd_link", "rgbd_rgb_link"),
    "rgbd_depth": ("rgbd_depth_optical_frame", "rgbd_link", "rgbd_depth_link"),
}

#: arm joints, in chain order: name -> (lower, upper) limits, radians
ARM_JOINTS = {"shoulder_pan_joint": (-2.5, 2.5), "shoulder_lift_joint": (-2.0, 2.0),
              "elbow_joint": (-2.5, 2.5), "wrist_joint": (-2.2, 2.2),
              "wrist_roll_joint": (-3.0, 3.0)}

#: camera models: width, height (px), fx, fy, cx, cy (px), plumb_bob D (5,)
CAMERAS = {
    "hand_camera": dict(width=640, height=480, fx=500.0, fy=500.0, cx=319.5, cy=239.5, D=[0.0] * 5),
    "world_camera": dict(width=640, height=480, fx=480.0, fy=480.0, cx=319.5, cy=239.5, D=[0.0] * 5),
    "rgbd_rgb": dict(width=640, height=480, fx=525.0, fy=525.0, cx=319.5, cy=239.5, D=[0.0] * 5),
}
#: the RGB-D camera's depth image (pinhole, no distortion; 16UC1 millimetres, 0 = no return)
DEPTH_CAMERAS = {"rgbd_depth": dict(width=320, height=240, fx=290.0, fy=290.0, cx=159.5, cy=119.5, D=[0.0] * 5)}
#: depth noise sigma on the optical axis at 1 m (metres); it grows with the square of the depth
DEPTH_NOISE_AT_1M = 0.002

#: 3D LiDAR (VLP-16-like): ring elevations (rad), azimuth step (rad), range limits (m)
LIDAR3D = dict(elevations=np.deg2rad(np.linspace(-15.0, 15.0, 16)), azimuth_step=np.deg2rad(0.2),
               range_min=0.3, range_max=100.0)
#: 2D LiDAR: LaserScan geometry
LIDAR2D = dict(angle_min=-np.deg2rad(135.0), angle_max=np.deg2rad(135.0), angle_increment=np.deg2rad(0.25),
               range_min=0.05, range_max=20.0)

# (name, type, parent, child, xyz, rpy, axis); revolute limits come from ARM_JOINTS
_JOINTS = [
    ("world_to_base", "fixed", "world", "base_link", (0, 0, 0), (0, 0, 0), None),
    ("shoulder_pan_joint", "revolute", "base_link", "shoulder_link", (-0.1, 0, 0.35), (0, 0, 0), (0, 0, 1)),
    ("shoulder_lift_joint", "revolute", "shoulder_link", "upper_arm_link", (0, 0, 0.15), (0, 0, 0), (0, 1, 0)),
    ("elbow_joint", "revolute", "upper_arm_link", "forearm_link", (0, 0, 0.45), (0, 0, 0), (0, 1, 0)),
    ("wrist_joint", "revolute", "forearm_link", "wrist_link", (0, 0, 0.40), (0, 0, 0), (0, 1, 0)),
    ("wrist_roll_joint", "revolute", "wrist_link", "ee_link", (0, 0, 0.10), (0, 0, 0), (0, 0, 1)),
    ("hand_camera_joint", "fixed", "ee_link", "hand_camera_link", (0.06, 0, 0.04), (0, -HALF_PI, 0), None),
    ("hand_camera_optical_joint", "fixed", "hand_camera_link", "hand_camera_optical_frame", (0, 0, 0),
     (-HALF_PI, 0, -HALF_PI), None),
    ("world_to_tripod", "fixed", "world", "tripod_base", (0.5, 0.9, 0), (0, 0, 0), None),
    ("tripod_joint", "fixed", "tripod_base", "tripod_top", (0, 0, 1.0), (0, 0, 0), None),
    ("world_camera_joint", "fixed", "tripod_top", "world_camera_link", (0.05, 0, 0), (0, 0.34, -0.69), None),
    ("world_camera_optical_joint", "fixed", "world_camera_link", "world_camera_optical_frame", (0, 0, 0),
     (-HALF_PI, 0, -HALF_PI), None),
    ("lidar3d_joint", "fixed", "tripod_top", "lidar3d_base_link", (0, 0, 0.12), (0, 0.40, -0.69), None),
    ("lidar3d_optical_joint", "fixed", "lidar3d_base_link", "lidar3d", (0, 0, 0.0377), (0, 0, 0), None),
    ("lidar2d_joint", "fixed", "base_link", "lidar2d_link", (0.32, 0, 0.40), (0, 0, 0), None),
    # the RGB-D camera looks at the first stop's board, about 1.9 m away (colour and depth 2.5 cm apart)
    ("rgbd_mount_joint", "fixed", "tripod_top", "rgbd_link", (0.05, 0, -0.10), (0, 0.265, -0.573), None),
    ("rgbd_rgb_joint", "fixed", "rgbd_link", "rgbd_rgb_link", (0, 0.0125, 0), (0, 0, 0), None),
    ("rgbd_rgb_optical_joint", "fixed", "rgbd_rgb_link", "rgbd_rgb_optical_frame", (0, 0, 0),
     (-HALF_PI, 0, -HALF_PI), None),
    ("rgbd_depth_joint", "fixed", "rgbd_link", "rgbd_depth_link", (0, -0.0125, 0), (0, 0, 0), None),
    ("rgbd_depth_optical_joint", "fixed", "rgbd_depth_link", "rgbd_depth_optical_frame", (0, 0, 0),
     (-HALF_PI, 0, -HALF_PI), None),
]

# The board held by the arm (the second scenario): the robot stands 1 m further forward (within
# reach of the tripod sensors' view), an uncertain mount on the end effector (the additional
# transform ee_link -> pattern_mount_link) and the board on the mount at a known pose: beside the
# arm's axis, 0.3 m out, its printed face looking along the end effector's x (so the wrist roll
# turns it to face any way around the arm).
_BOARD_MID = (0.3, 0.21)  # the demo board's centre in its own frame (11 x 8 corners of 0.06 m)
_BOARD_ON_MOUNT = np.array([[0.0, 0.0, -1.0], [1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])  # pattern axes in the mount frame
HELD_BASE = (1.0, 0.0, 0.0)
HELD_JOINTS = [
    ("pattern_mount_joint", "fixed", "ee_link", "pattern_mount_link", (0, 0, 0.10), (0, 0, 0), None),
    ("pattern_joint", "fixed", "pattern_mount_link", "pattern_link",
     tuple(np.array([0.0, 0.0, 0.30]) - _BOARD_ON_MOUNT @ [_BOARD_MID[0], _BOARD_MID[1], 0.0]),
     tuple(rpy_from_matrix(_BOARD_ON_MOUNT)), None),
]

# link -> visual primitive (geometry xml, origin xyz, rgba)
_VISUALS = {
    "base_link": ('<box size="0.6 0.5 0.35"/>', (0, 0, 0.175), "0.3 0.3 0.35 1"),
    "shoulder_link": ('<cylinder radius="0.07" length="0.15"/>', (0, 0, 0.075), "0.9 0.5 0.1 1"),
    "upper_arm_link": ('<cylinder radius="0.05" length="0.45"/>', (0, 0, 0.225), "0.9 0.5 0.1 1"),
    "forearm_link": ('<cylinder radius="0.04" length="0.40"/>', (0, 0, 0.2), "0.9 0.5 0.1 1"),
    "wrist_link": ('<cylinder radius="0.035" length="0.10"/>', (0, 0, 0.05), "0.2 0.2 0.2 1"),
    "ee_link": ('<box size="0.08 0.08 0.04"/>', (0, 0, 0.02), "0.2 0.2 0.2 1"),
    "hand_camera_link": ('<box size="0.03 0.08 0.03"/>', (0, 0, 0), "0.1 0.1 0.8 1"),
    "tripod_base": ('<cylinder radius="0.02" length="1.0"/>', (0, 0, 0.5), "0.5 0.5 0.5 1"),
    "tripod_top": ('<box size="0.12 0.12 0.02"/>', (0, 0, 0), "0.5 0.5 0.5 1"),
    "world_camera_link": ('<box size="0.04 0.10 0.04"/>', (0, 0, 0), "0.1 0.1 0.8 1"),
    "lidar3d_base_link": ('<cylinder radius="0.0516" length="0.0717"/>', (0, 0, 0.0359), "0.2 0.6 0.2 1"),
    "lidar2d_link": ('<cylinder radius="0.03" length="0.05"/>', (0, 0, 0), "0.2 0.6 0.2 1"),
    "rgbd_link": ('<box size="0.03 0.18 0.03"/>', (0, 0, 0), "0.15 0.15 0.15 1"),
}


def _fmt(vals):
    return " ".join(f"{float(v):.12g}" for v in vals)


def nominal_origins(held=False):
    """``{joint name: T_parent_child (4, 4)}`` of every joint of the nominal description (with
    ``held``, the board's mount joints too)."""
    out = {name: matrix_from_xyz_rpy(xyz, rpy) for name, _t, _p, _c, xyz, rpy, _a in
           _JOINTS + (HELD_JOINTS if held else [])}
    if held:
        out["world_to_base"] = matrix_from_xyz_rpy(HELD_BASE, (0, 0, 0))
    return out


def atomic_offsets(seed=0):
    """The true-minus-nominal offsets of the atomic joints, drawn from ``seed``.

    Returns
    -------
    dict[str, ndarray (4, 4)]
        Per sensor, ``offset`` such that ``T_true = T_nominal @ offset``; translation norm in
        [0.02, 0.05] m, rotation angle in [2, 5] degrees, directions uniform on the sphere.
    """
    rng = np.random.default_rng([seed, 29])
    out = {}
    for sensor in ATOMIC_JOINTS:  # fixed order, so a seed always gives the same offsets
        t = rng.uniform(0.02, 0.05)
        r = np.deg2rad(rng.uniform(2.0, 5.0))
        out[sensor] = perturb(np.eye(4), t, r, rng)
    return out


def urdf_text(origins=None, name="atom_demo_robot", held=False):
    """URDF XML text of the demo robot, with joint origins ``origins`` ({joint: (4, 4)}) when given;
    with ``held``, the board's mount on the end effector (:data:`HELD_JOINTS`) too."""
    joints = _JOINTS + (HELD_JOINTS if held else [])
    origins = {**nominal_origins(held), **(origins or {})}
    lines = ['<?xml version="1.0"?>',
             "<!-- Generated by atom_rviz_calibration.demo.robot; do not edit by hand. -->",
             f'<robot name="{name}">',
             '  <material name="demo_grey"><color rgba="0.5 0.5 0.5 1"/></material>',
             '  <link name="world"/>']
    for name_j, jtype, parent, child, _xyz, _rpy, axis in joints:
        vis = _VISUALS.get(child)
        if vis is None:
            lines.append(f'  <link name="{child}"/>')
        else:
            geom, xyz, rgba = vis
            lines += [f'  <link name="{child}">', "    <visual>", f'      <origin xyz="{_fmt(xyz)}" rpy="0 0 0"/>',
                      f"      <geometry>{geom}</geometry>",
                      f'      <material name="{child}_colour"><color rgba="{rgba}"/></material>',
                      "    </visual>", "  </link>"]
        xyz, rpy = xyz_rpy_from_matrix(origins[name_j])
        lines += [f'  <joint name="{name_j}" type="{jtype}">', f'    <parent link="{parent}"/>',
                  f'    <child link="{child}"/>', f'    <origin xyz="{_fmt(xyz)}" rpy="{_fmt(rpy)}"/>']
        if axis is not None:
            lo, hi = ARM_JOINTS[name_j]
            lines += [f'    <axis xyz="{_fmt(axis)}"/>',
                      f'    <limit lower="{lo}" upper="{hi}" effort="100" velocity="1.5"/>']
        lines.append("  </joint>")
    lines.append("</robot>")
    return "\n".join(lines) + "\n"


def nominal_urdf():
    """URDF text of the nominal description (committed as demo/urdf/demo_robot.urdf)."""
    return urdf_text()


#: the true arm's position biases (rad): true position = encoder position + bias
JOINT_BIASES = {"shoulder_lift_joint": 0.006, "elbow_joint": -0.008}
#: the true arm's origin errors: true origin parameter = nominal + error (m; rad for rpy)
JOINT_ORIGIN_ERRORS = {"wrist_joint": {"origin_x": 0.003, "origin_z": -0.004}}
_ORIGIN_KEYS = ("origin_x", "origin_y", "origin_z", "origin_roll", "origin_pitch", "origin_yaw")


def with_origin_errors(origins, errors):
    """``{joint: T}`` of the joints in ``errors`` ({joint: {"origin_x" ...: delta}}) with their
    origin parameters (xyz, URDF rpy) moved by the deltas; ``origins`` {joint: T} nominal."""
    out = {}
    for name, err in errors.items():
        xyz, rpy = xyz_rpy_from_matrix(origins[name])
        p = np.r_[xyz, rpy] + np.array([err.get(k, 0.0) for k in _ORIGIN_KEYS])
        out[name] = matrix_from_xyz_rpy(p[:3], p[3:])
    return out


def true_origins(seed=0):
    """``{joint name: T_parent_child (4, 4)}`` of the true description's changed joints: the
    atomic joints' and the arm's :data:`JOINT_ORIGIN_ERRORS`."""
    nominal = nominal_origins()
    out = {ATOMIC_JOINTS[s]: nominal[ATOMIC_JOINTS[s]] @ off for s, off in atomic_offsets(seed).items()}
    out.update(with_origin_errors(nominal, JOINT_ORIGIN_ERRORS))
    return out


def true_urdf(seed=0):
    """URDF text of the true description for ``seed`` (seed 0: demo/urdf/demo_robot_true.urdf)."""
    return urdf_text(true_origins(seed), name="atom_demo_robot")


def nominal_robot(held=False):
    """The nominal description as a :class:`~atom_rviz_calibration.geometry.urdf.Robot` (``held``:
    with the board's mount)."""
    return Robot(urdf_text(held=held), source="demo nominal robot")


def true_robot(seed=0):
    """The true description for ``seed`` as a :class:`~atom_rviz_calibration.geometry.urdf.Robot`."""
    return Robot(true_urdf(seed), source=f"demo true robot (seed {seed})")


def camera_matrix(sensor):
    """``(K (3, 3), D (5,), width, height)`` of demo camera ``sensor`` (rgb or depth)."""
    c = CAMERAS.get(sensor) or DEPTH_CAMERAS[sensor]
    K = np.array([[c["fx"], 0.0, c["cx"]], [0.0, c["fy"], c["cy"]], [0.0, 0.0, 1.0]])
    return K, np.array(c["D"], dtype=float), c["width"], c["height"]


def camera_info_dict(sensor):
    """The dataset's ``sensors.<s>.camera_info`` (sensor_msgs/CameraInfo fields) of a demo camera
    (rgb or depth)."""
    K, D, w, h = camera_matrix(sensor)
    P = np.hstack([K, np.zeros((3, 1))])
    return {"height": h, "width": w, "distortion_model": "plumb_bob", "D": [float(v) for v in D],
            "K": [float(v) for v in K.ravel()], "R": [1.0, 0, 0, 0, 1.0, 0, 0, 0, 1.0],
            "P": [float(v) for v in P.ravel()]}


def sensor_pose(robot, sensor, joints):
    """``T_world_<data frame>`` (4, 4) of ``sensor`` on ``robot`` at ``joints`` ({name: rad})."""
    return robot.fk("world", SENSOR_FRAMES[sensor][0], joints)


def offset_between(nominal, true, sensor):
    """``inv(T_nominal) @ T_true`` (4, 4) of ``sensor``'s atomic joint between two Robots."""
    j = ATOMIC_JOINTS[sensor]
    return invert(nominal.joints[j].origin) @ true.joints[j].origin
