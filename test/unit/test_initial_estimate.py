"""Tests for initial_estimate.py: pose validation, reset semantics, saving, floating description."""
import os
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from atom_rviz_calibration.geometry import transforms as tf
from atom_rviz_calibration.estimate import (InitialEstimateError, SensorPoses, default_output_path,
                                                     floating_description, pose_from_msg_values,
                                                     save_initial_estimate)
from atom_rviz_calibration.geometry import Robot

URDF = """<?xml version="1.0"?>
<robot name="r">
  <!-- keep me -->
  <link name="world"/><link name="base"/><link name="ee"/><link name="cam"/><link name="cam_optical"/>
  <link name="lidar"/>
  <joint name="arm" type="revolute"><parent link="world"/><child link="ee"/>
    <origin xyz="0 0 1" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="cam_joint" type="fixed"><parent link="ee"/><child link="cam"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/></joint>
  <joint name="cam_optical_joint" type="fixed"><parent link="cam"/><child link="cam_optical"/>
    <origin xyz="0 0 0" rpy="-1.5707963 0 -1.5707963"/></joint>
  <joint name="lidar_joint" type="fixed"><parent link="world"/><child link="lidar"/>
    <origin xyz="1 2 3" rpy="0 0 0.5"/></joint>
</robot>
"""
SENSORS = {
    "cam": {"link": "cam_optical", "parent_link": "ee", "child_link": "cam", "modality": "rgb"},
    "lidar": {"link": "lidar", "parent_link": "world", "child_link": "lidar", "modality": "lidar3d"},
}
RNG = np.random.default_rng(3)


def make(anchored=None):
    return SensorPoses(Robot(URDF), SENSORS, anchored)


def random_pose():
    v = RNG.normal(size=3)
    return tf.matrix_from_rotvec_trans(v / np.linalg.norm(v) * RNG.uniform(0, 3), RNG.normal(size=3))


def test_initial_poses_come_from_the_urdf_and_anchored_is_left_out():
    p = make()
    assert p.sensors == ["cam", "lidar"]
    assert np.allclose(p.pose("lidar"), tf.matrix_from_xyz_rpy([1, 2, 3], [0, 0, 0.5]))
    assert make("cam").sensors == ["lidar"]
    with pytest.raises(InitialEstimateError, match="unknown sensor 'cam'"):
        make("cam").pose("cam")


def test_set_reset_and_save_semantics():
    p = make()
    T0 = p.pose("cam")
    T1 = random_pose()
    p.set_pose("cam", T1)
    assert np.allclose(p.pose("cam"), T1)
    p.reset("cam")
    assert np.allclose(p.pose("cam"), T0)
    p.set_pose("cam", T1)
    p.mark_saved()
    p.set_pose("cam", random_pose())
    p.set_pose("lidar", random_pose())
    p.reset_all()
    assert np.allclose(p.pose("cam"), T1)  # reset restores the last *saved* pose
    assert np.allclose(p.pose("lidar"), p.saved_pose("lidar"))


@pytest.mark.parametrize("trans,quat,match", [
    ([np.nan, 0, 0], [0, 0, 0, 1], "not finite"),
    ([0, 0, 0], [0, 0, 0, np.inf], "not finite"),
    ([0, 0, 0], [0, 0, 0, 0.5], "norm"),
    ([0, 0, 0], [0, 0, 0, 0], "norm"),
    ([1e9, 0, 0], [0, 0, 0, 1], "exceeds"),
    ([0, 0], [0, 0, 0, 1], "expected 3"),
])
def test_malformed_pose_values_are_rejected(trans, quat, match):
    with pytest.raises(InitialEstimateError, match=match):
        pose_from_msg_values(trans, quat)


def test_pose_values_in_the_wrong_frame_are_rejected_and_state_kept():
    p = make()
    T0 = p.pose("cam")
    with pytest.raises(InitialEstimateError, match="expected 'ee'"):
        p.set_pose_values("cam", [0, 0, 0], [0, 0, 0, 1], frame_id="world")
    with pytest.raises(InitialEstimateError):
        p.set_pose_values("cam", [np.nan, 0, 0], [0, 0, 0, 1], frame_id="ee")
    assert np.allclose(p.pose("cam"), T0)
    q = tf.quat_from_rotvec([0.1, 0.2, 0.3]) * 1.001  # slightly off unit: accepted, normalised
    p.set_pose_values("cam", [0.5, 0, 0], q, frame_id="/ee")
    assert np.allclose(p.pose("cam")[:3, :3], tf.matrix_from_rotvec([0.1, 0.2, 0.3]), atol=1e-9)


def test_save_changes_only_the_atomic_origins(tmp_path):
    p = make()
    T = random_pose()
    p.set_pose("lidar", T)
    out = save_initial_estimate(p, URDF, str(tmp_path / "r_initial_estimate.urdf"))
    text = open(out).read()
    assert "<!-- keep me -->" in text
    saved = Robot(text)
    assert np.allclose(saved.joints["lidar_joint"].origin, T, atol=1e-7)
    assert np.allclose(saved.joints["cam_joint"].origin, p.pose("cam"), atol=1e-9)
    assert np.allclose(saved.joints["cam_optical_joint"].origin, Robot(URDF).joints["cam_optical_joint"].origin)
    # every line that is not an atomic joint's origin is byte-identical
    changed = [a for a, b in zip(URDF.splitlines(), text.splitlines()) if a != b]
    assert all("<origin" in line for line in changed) and 1 <= len(changed) <= 2


def test_save_xacro_macro_falls_back_to_expanded_urdf(tmp_path):
    p = make()
    xacro_text = '<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro"><xacro:macro name="m"/></robot>'
    with pytest.raises(InitialEstimateError, match="not written literally"):
        save_initial_estimate(p, xacro_text, str(tmp_path / "x.urdf.xacro"))
    out = save_initial_estimate(p, xacro_text, str(tmp_path / "x_initial_estimate.urdf.xacro"), expanded_urdf=URDF)
    assert out.endswith("x_initial_estimate.urdf") and os.path.isfile(out)


def test_save_to_unwritable_path_is_a_typed_error(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(InitialEstimateError, match="cannot write"):
        save_initial_estimate(make(), URDF, str(blocker / "sub" / "out.urdf"))


def test_default_output_path():
    assert default_output_path("/a/robot.urdf.xacro") == "/a/robot_initial_estimate.urdf.xacro"
    assert default_output_path("/a/robot.urdf") == "/a/robot_initial_estimate.urdf"
    assert default_output_path("/a/robot.xacro") == "/a/robot_initial_estimate.xacro"


def test_floating_description_changes_only_the_named_joints():
    out = ET.fromstring(floating_description(URDF, ["cam_joint", "lidar_joint"]))
    types = {j.get("name"): j.get("type") for j in out.findall("joint")}
    assert types == {"arm": "revolute", "cam_joint": "floating", "cam_optical_joint": "fixed",
                     "lidar_joint": "floating"}
    with pytest.raises(InitialEstimateError, match="no joint"):
        floating_description(URDF, ["nope"])


def test_xacro_source_is_edited_in_place_and_still_expands(tmp_path):
    pytest.importorskip("xacro")
    xacro_text = URDF.replace('<robot name="r">', '<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro">\n'
                              '  <xacro:property name="arm_h" value="1"/>').replace(
        '<origin xyz="0 0 1" rpy="0 0 0"/><axis', '<origin xyz="0 0 ${arm_h}" rpy="0 0 0"/><axis')
    src = tmp_path / "r.urdf.xacro"
    src.write_text(xacro_text)
    p = SensorPoses(Robot.from_file(str(src)), SENSORS)
    T = random_pose()
    p.set_pose("cam", T)
    out = save_initial_estimate(p, xacro_text, default_output_path(str(src)))
    assert out == str(tmp_path / "r_initial_estimate.urdf.xacro")
    text = open(out).read()
    assert '<xacro:property name="arm_h" value="1"/>' in text and "${arm_h}" in text
    saved = Robot.from_file(out)
    assert np.allclose(saved.joints["cam_joint"].origin, T, atol=1e-7)
    assert np.allclose(saved.joints["arm"].origin, tf.matrix_from_xyz_rpy([0, 0, 1], [0, 0, 0]))
