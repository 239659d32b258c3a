"""Synthetic problems with robot-joint errors and an arm-held board, with known ground truth (for
tests and benchmarks), in memory.

Built on the demo robot and its simulator with perfect labels (exact corner projections + pixel
noise, exact ray hits + range noise): the true robot differs from the nominal one at the four
atomic joints (as the demo's), by ``position_bias`` on some arm joints (the joints really stand
at their recorded position plus the bias) and by origin errors on others; with ``held`` the arm
holds the board on an uncertain mount (:mod:`..demo.held`). The dataset records the nominal
transforms at the recorded joint positions. Pure Python; never imports rospy.
"""
import copy

import numpy as np

from ..demo import held as held_scenario
from ..demo import robot
from ..demo.config import demo_config, demo_joints
from ..demo.maker import assemble
from ..demo.scenario import scenario
from ..demo.sim import DemoSim
from ..geometry import Robot, xyz_rpy_from_matrix
from ..optim.joints import PARAMS

#: the demo robot's position biases (rad) and origin error (m), the defaults
BIASES, ORIGIN_ERRORS = robot.JOINT_BIASES, robot.JOINT_ORIGIN_ERRORS


def make_arm_dataset(n=20, seed=0, biases=None, origin_errors=None, calibrate=None, held=False, image_noise=0.5,
                     range_noise=0.01, joint_records=False):
    """Dataset dict + in-memory clouds + truth + the nominal robot.

    Parameters
    ----------
    biases : dict or None
        {joint: true position bias}, default :data:`BIASES` (``{}`` for none).
    origin_errors : dict or None
        {joint: {"origin_x" ...: true minus nominal}} (m / rad), default :data:`ORIGIN_ERRORS`.
    calibrate : dict or None
        ``calibration_config.joints``; default: the erroneous parameters (``demo.config.demo_joints``).
    held : bool
        The held-board scenario (the mount is the additional transform ``pattern_mount``).
    joint_records : bool
        Keep ATOM's joint fields (``joint_type``, ``axis``, ``parent_link``, ``child_link``, ...) in
        every collection's joint records, so no description is needed; else the records hold
        ``position`` only.

    Returns
    -------
    dataset : dict
    clouds : dict {(collection, sensor): ndarray (n, 3)}
        The 3D LiDAR's points; the depth camera's image (h, w) uint16 millimetres.
    truth : dict
        ``{"sensors": {s: T (4, 4)}, "joints": {j: {param: value}}, "additional_tfs": {name: T}}``.
    nominal : geometry Robot
    """
    biases = dict(BIASES if biases is None else biases)
    origin_errors = copy.deepcopy(ORIGIN_ERRORS if origin_errors is None else origin_errors)
    nominal_origins = robot.nominal_origins(held)
    true_origins = {**(held_scenario.true_origins(seed) if held else robot.true_origins(seed)),
                    **{j: nominal_origins[j] for j in robot.JOINT_ORIGIN_ERRORS},
                    **robot.with_origin_errors(nominal_origins, origin_errors)}
    nominal = Robot(robot.urdf_text(held=held), source="testing nominal robot")
    true = Robot(robot.urdf_text(true_origins, held=held), source="testing true robot")
    sim = DemoSim(seed, nominal=nominal, true=true, biases=biases)
    cfg = demo_config()
    if held:
        cfg = held_scenario.held_config(cfg)
        stops = held_scenario.held_stops(sim, n, seed)
    else:
        stops = scenario(n, seed, sim.pattern)
    cfg["joints"] = demo_joints(biases, origin_errors) if calibrate is None else calibrate
    dataset, fields = assemble(sim, stops, cfg, seed, "perfect", image_noise, range_noise)
    clouds = {(c, s): f["depth"] if "depth" in f else np.column_stack([f["x"], f["y"], f["z"]])
              for c, per in fields.items() for s, f in per.items()}
    for col in dataset["collections"].values():
        for name, rec in col["joints"].items():
            if not joint_records:  # positions only, as a writer without the description records them
                col["joints"][name] = {"position": rec["position"]}
                continue
            j = nominal.joints[name]
            rec.update(joint_type=j.type, axis=j.axis.tolist(), parent_link=j.parent, child_link=j.child)
    truth = {"sensors": {s: true.joints[j].origin for s, j in robot.ATOMIC_JOINTS.items()}, "joints": {},
             "additional_tfs": {name: true.joints[j].origin for name, j in held_scenario.ADDITIONAL.items()} if held else {}}
    for name in robot.ARM_JOINTS:
        xyz, rpy = xyz_rpy_from_matrix(true.joints[name].origin)
        truth["joints"][name] = dict(zip(PARAMS, [float(v) for v in np.r_[xyz, rpy, biases.get(name, 0.0)]]))
    return dataset, clouds, truth, nominal
