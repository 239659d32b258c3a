"""The demo robot: committed URDFs equal the generator's output; nominal vs true differ by exactly
the generated offsets, only at the atomic joints; the config matches the robot."""
import os

import numpy as np
import pytest

from atom_rviz_calibration.geometry import transforms as tf
from atom_rviz_calibration.demo import robot
from atom_rviz_calibration.demo.config import CONFIG_FILE, NOMINAL_URDF, TRUE_URDF, demo_config
from atom_rviz_calibration.geometry import Robot


def test_committed_urdfs_equal_generator():
    with open(NOMINAL_URDF, encoding="utf-8") as f:
        assert f.read() == robot.nominal_urdf()
    with open(TRUE_URDF, encoding="utf-8") as f:
        assert f.read() == robot.true_urdf(0)


@pytest.mark.parametrize("seed", [0, 1, 7])
def test_true_differs_by_exactly_the_offsets(seed):
    nominal, true = Robot(robot.nominal_urdf()), robot.true_robot(seed)
    assert set(nominal.joints) == set(true.joints) and nominal.links == true.links
    offsets = robot.atomic_offsets(seed)
    atomic = set(robot.ATOMIC_JOINTS.values())
    for name, j in nominal.joints.items():
        t = true.joints[name]
        assert (t.parent, t.child, t.type) == (j.parent, j.child, j.type)
        if name in atomic:
            continue
        if name in robot.JOINT_ORIGIN_ERRORS:  # the arm's origin error: exactly the stated deltas
            (xn, rn), (xt, rt) = tf.xyz_rpy_from_matrix(j.origin), tf.xyz_rpy_from_matrix(t.origin)
            err = robot.JOINT_ORIGIN_ERRORS[name]
            want = [err.get(k, 0.0) for k in ("origin_x", "origin_y", "origin_z", "origin_roll", "origin_pitch",
                                               "origin_yaw")]
            np.testing.assert_allclose(np.r_[xt - xn, rt - rn], want, atol=1e-9)
            continue
        np.testing.assert_allclose(t.origin, j.origin, atol=1e-12)
    for sensor, joint in robot.ATOMIC_JOINTS.items():
        off = robot.offset_between(nominal, true, sensor)
        np.testing.assert_allclose(off, offsets[sensor], atol=1e-9)  # URDF text keeps 12 digits
        dt, dr = tf.transform_error(off, np.eye(4))
        assert 0.02 - 1e-9 <= dt <= 0.05 + 1e-9, (sensor, dt)
        assert np.deg2rad(2) - 1e-9 <= dr <= np.deg2rad(5) + 1e-9, (sensor, np.degrees(dr))


def test_offsets_depend_on_seed():
    a, b = robot.atomic_offsets(0), robot.atomic_offsets(1)
    assert not np.allclose(a["lidar3d"], b["lidar3d"])
    np.testing.assert_array_equal(robot.atomic_offsets(3)["hand_camera"], robot.atomic_offsets(3)["hand_camera"])


def test_frames_and_chains():
    r = robot.nominal_robot()
    for sensor, (link, parent, child) in robot.SENSOR_FRAMES.items():
        assert r.joint_between(parent, child).name == robot.ATOMIC_JOINTS[sensor]
        chain = [j.name for j in r.chain("world", link)]
        assert robot.ATOMIC_JOINTS[sensor] in chain
    # the optical frames follow ROS: z forward = camera_link x
    T = r.fk("hand_camera_link", "hand_camera_optical_frame")
    np.testing.assert_allclose(T[:3, 2], [1, 0, 0], atol=1e-9)
    assert len([j for j in r.moving_joints()]) >= 3


def test_config_file_matches_demo_config():
    config = pytest.importorskip("atom_rviz_calibration.config")
    data = config.load_config(CONFIG_FILE).data
    expected = demo_config()
    for key in ("world_link", "sensors", "calibration_patterns", "max_duration_between_msgs"):
        assert data[key] == expected[key], key
    assert not data.get("anchored_sensor")
    assert data["description_file"].endswith("demo/urdf/demo_robot.urdf")
    assert os.path.isfile(NOMINAL_URDF)
