"""The held-board scenario: the arm holds the board on an uncertain mount and shows it to the
tripod's sensors.

The robot stands 1 m further forward than in the board-on-a-stand scenario (:data:`.robot.HELD_BASE`),
the board sits on a plate ``pattern_mount_link`` whose mount on the end effector
(``pattern_mount_joint``, ``ee_link -> pattern_mount_link``) is known only roughly: it is the
additional transform ``pattern_mount`` being calibrated, with the world camera and the LiDARs,
from the arm's known kinematics. The board's place on the plate (``pattern_joint``) is known (the
pattern is ``fixed`` on ``pattern_mount_link`` and held there with ``-ap``). The true mount differs
from the nominal one by 2-4 cm and 2-4 degrees (drawn from the seed). Pure Python.
"""
import copy

import numpy as np

from ..geometry import Robot, perturb
from . import robot
from .config import CONFIG_FILE
from .scenario import held_scenario
from .sim import DemoSim

#: the demo's scenarios: the board on its stand, or held by the arm
SCENARIOS = ("board", "held")
#: additional transform name -> its joint in the description
ADDITIONAL = {"pattern_mount": "pattern_mount_joint"}
MOUNT = {"parent_link": "ee_link", "child_link": "pattern_mount_link"}


def mount_offset(seed=0):
    """``offset`` (4, 4) with ``T_true = T_nominal @ offset`` of the board's mount."""
    rng = np.random.default_rng([seed, 31])
    return perturb(np.eye(4), rng.uniform(0.02, 0.04), np.deg2rad(rng.uniform(2.0, 4.0)), rng)


def true_origins(seed=0):
    """The true description's changed joint origins: the atomic joints' and the mount's."""
    nominal = robot.nominal_origins(held=True)
    return {**robot.true_origins(seed), "pattern_mount_joint": nominal["pattern_mount_joint"] @ mount_offset(seed)}


def held_urdfs(seed=0):
    """``(nominal URDF text, true URDF text)`` of the held-board robot."""
    return robot.urdf_text(held=True), robot.urdf_text(true_origins(seed), held=True)


def held_sim(seed=0, pattern_type="charuco", **kw):
    """A :class:`~.sim.DemoSim` of the held-board robot (nominal and true descriptions)."""
    nominal, true = held_urdfs(seed)
    return DemoSim(seed, pattern_type, nominal=Robot(nominal, source="demo nominal robot (held board)"),
                   true=Robot(true, source=f"demo true robot (held board, seed {seed})"), **kw)


def held_stops(sim, n, seed=0):
    """``n`` stops of the scenario, the board's true pose from ``sim``'s true robot."""
    return held_scenario(n, seed, sim.nominal,
                         lambda joints: sim.true.fk("world", "pattern_link", sim.true_joints(joints)), sim.pattern)


def held_config(cfg):
    """The demo config changed for the scenario: the pattern on the mount (fixed), the mount an
    additional transform, the held-board description (``nominal.urdf`` beside the dataset)."""
    out = copy.deepcopy(cfg)
    out["description_file"] = "nominal.urdf"
    out["additional_tfs"] = {"pattern_mount": dict(MOUNT)}
    out["calibration_patterns"]["pattern_1"].update(parent_link="pattern_mount_link", link="pattern_link", fixed=True)
    return out


#: the committed held-board description and config (for the simulator's ``scenario: held``)
HELD_URDF_URL = "package://atom_rviz_calibration/demo/urdf/demo_robot_held.urdf"


def held_config_text(text, description="nominal.urdf"):
    """The demo's config.yml text changed like :func:`held_config` (comments kept); its
    ``description_file`` is ``description`` (the dataset maker's ``nominal.urdf`` beside the
    dataset, or :data:`HELD_URDF_URL` for the committed ``demo/calibration/config_held.yml``)."""
    new = (text.replace('description_file: "package://atom_rviz_calibration/demo/urdf/demo_robot.urdf"',
                        f'description_file: "{description}"')
           .replace("additional_tfs: {}", 'additional_tfs:\n  pattern_mount:\n    parent_link: "ee_link"\n'
                                          '    child_link: "pattern_mount_link"')
           .replace('    parent_link: "world"\n    fixed: false', '    parent_link: "pattern_mount_link"\n    fixed: true'))
    if new.count("pattern_mount_link") != 2 or description not in new:
        raise ValueError("the demo config.yml does not have the expected lines to change for the held-board scenario")
    return new


def committed_config_text():
    """The text of ``demo/calibration/config_held.yml`` (the simulator's ``scenario: held``): the
    demo config changed like :func:`held_config_text`, describing the committed held robot, and
    without the hand camera."""
    with open(CONFIG_FILE, encoding="utf-8") as f:
        text = held_config_text(f.read(), HELD_URDF_URL)
    # without the hand camera: beside the board's mount it sees the board edge-on, if at all
    start, end = text.index("  hand_camera:\n"), text.index("  world_camera:\n")
    text = text[:start] + text[end:]
    return text.replace("of the bundled demo robot.\n", "of the bundled demo robot holding the board\n"
                        "# on an uncertain mount (the simulator with scenario: held; calibrate with -ap), without\n"
                        "# its hand camera.\n", 1)
