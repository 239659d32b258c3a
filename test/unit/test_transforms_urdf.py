"""Tests for transforms.py, urdf.py and patterns.py (synthetic, seeded)."""
import numpy as np
import pytest

from atom_rviz_calibration.geometry import transforms as tf
from atom_rviz_calibration.geometry import Pattern
from atom_rviz_calibration.errors import UrdfError
from atom_rviz_calibration.geometry import Robot, update_joint_origins_text

RNG = np.random.default_rng(7)

URDF = """<?xml version="1.0"?>
<robot name="r">
  <!-- a comment that must survive -->
  <link name="world"/><link name="base"/><link name="ee"/><link name="cam"/><link name="cam_optical"/>
  <joint name="world_joint" type="fixed"><parent link="world"/><child link="base"/>
    <origin xyz="1 0 0" rpy="0 0 0"/></joint>
  <joint name="arm" type="revolute"><parent link="base"/><child link="ee"/>
    <origin xyz="0 0 1" rpy="0 0 0"/><axis xyz="0 0 1"/></joint>
  <joint name="cam_joint" type="fixed"><parent link="ee"/><child link="cam"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/></joint>
  <joint name="cam_optical_joint" type="fixed"><parent link="cam"/><child link="cam_optical"/>
    <origin xyz="0 0 0" rpy="-1.5707963 0 -1.5707963"/></joint>
</robot>
"""


def random_rotvec():
    v = RNG.normal(size=3)
    return v / np.linalg.norm(v) * RNG.uniform(0, np.pi * 0.99)


@pytest.mark.parametrize("i", range(20))
def test_rotation_round_trips(i):
    rv = random_rotvec()
    R = tf.matrix_from_rotvec(rv)
    assert np.allclose(R @ R.T, np.eye(3), atol=1e-12)
    assert np.allclose(tf.rotvec_from_matrix(R), rv, atol=1e-9)
    assert np.allclose(tf.matrix_from_quat(tf.quat_from_matrix(R)), R, atol=1e-12)
    assert np.allclose(tf.matrix_from_rpy(tf.rpy_from_matrix(R)), R, atol=1e-9)
    assert np.allclose(tf.matrix_from_quat(tf.quat_from_rotvec(rv)), R, atol=1e-12)


def test_rpy_is_urdf_fixed_axis_order():
    r, p, y = 0.1, -0.2, 0.3
    Rx = tf.matrix_from_rotvec([r, 0, 0])
    Ry = tf.matrix_from_rotvec([0, p, 0])
    Rz = tf.matrix_from_rotvec([0, 0, y])
    assert np.allclose(tf.matrix_from_rpy([r, p, y]), Rz @ Ry @ Rx)


def test_quaternion_is_ros_order_and_rejects_nan():
    q = tf.quat_from_rotvec([0, 0, np.pi / 2])
    assert np.allclose(q, [0, 0, np.sqrt(0.5), np.sqrt(0.5)])
    with pytest.raises(ValueError, match="quaternion"):
        tf.matrix_from_quat([np.nan, 0, 0, 1])


def test_invert_concat_and_error():
    T = tf.matrix_from_rotvec_trans(random_rotvec(), RNG.normal(size=3))
    assert np.allclose(tf.concat(T, tf.invert(T)), np.eye(4), atol=1e-12)
    P = tf.perturb(T, 0.1, np.radians(10), RNG)
    dt, dr = tf.transform_error(P, T)
    assert dt == pytest.approx(0.1, abs=1e-9)
    assert np.degrees(dr) == pytest.approx(10, abs=1e-7)


def test_chain_and_fk():
    robot = Robot(URDF)
    names = [j.name for j in robot.chain("world", "cam_optical")]
    assert names == ["world_joint", "arm", "cam_joint", "cam_optical_joint"]
    T = robot.fk("world", "cam", {"arm": np.pi / 2})
    assert np.allclose(T[:3, 3], [1.0, 0.1, 1.0], atol=1e-12)
    # fk between siblings/up the tree goes through the root
    assert np.allclose(robot.fk("cam", "world", {"arm": 0.3}), tf.invert(robot.fk("world", "cam", {"arm": 0.3})))
    assert robot.moving_joints() == ["arm"]
    assert robot.joint_between("ee", "cam").name == "cam_joint"


def test_chain_errors_name_the_links():
    robot = Robot(URDF)
    with pytest.raises(UrdfError, match="'nowhere'"):
        robot.chain("world", "nowhere")
    with pytest.raises(UrdfError, match="not an ancestor"):
        robot.chain("cam", "base")
    with pytest.raises(UrdfError, match="no joint joins"):
        robot.joint_between("world", "cam")
    with pytest.raises(UrdfError, match="not valid XML"):
        Robot("<robot><link></robot>")


def test_update_joint_origin_text_keeps_everything_else():
    T = tf.matrix_from_xyz_rpy([0.2, 0.01, -0.03], [0.1, 0.2, 0.3])
    out = update_joint_origins_text(URDF, {"cam_joint": T})
    assert "<!-- a comment that must survive -->" in out
    robot = Robot(out)
    assert np.allclose(robot.joints["cam_joint"].origin, T, atol=1e-8)
    # every other joint is byte-identical
    assert out.count('<origin xyz="1 0 0" rpy="0 0 0"/>') == 1
    assert len(out.splitlines()) == len(URDF.splitlines())
    with pytest.raises(UrdfError, match="not written literally"):
        update_joint_origins_text(URDF, {"missing_joint": T})


def test_pattern_geometry():
    p = Pattern({"pattern_type": "charuco", "dimension": {"x": 4, "y": 3}, "size": 0.1,
                 "inner_size": 0.07, "border_size": {"x": 0.15, "y": 0.12}})
    assert p.corners.shape == (12, 3)
    assert np.allclose(p.corners[5], [0.1, 0.1, 0.0])  # id 5 = (ix 1, iy 1)
    assert p.extent == pytest.approx((-0.15, 0.45, -0.12, 0.32))
    lp = p.limit_points(step=0.01)
    assert np.all(p.contains(lp, margin=1e-9))
    assert np.max(np.linalg.norm(np.diff(lp, axis=0), axis=1)) <= 0.01 + 1e-9
