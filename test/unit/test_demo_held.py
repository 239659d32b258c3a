"""The held-board scenario as the simulator streams it (scenario: held): the committed description
and config equal their generators, the board moves with the arm's true kinematics (at stops and
while moving), the ground truth names the mount; a bad scenario is refused by name."""
import os

import numpy as np
import pytest

from atom_rviz_calibration.config import load_config
from atom_rviz_calibration.demo import held, robot
from atom_rviz_calibration.demo.config import ROOT, DemoError
from atom_rviz_calibration.demo.stream import Stream
from atom_rviz_calibration.geometry import Robot, transform_error

HELD_URDF = os.path.join(ROOT, "demo", "urdf", "demo_robot_held.urdf")
HELD_CONFIG = os.path.join(ROOT, "demo", "calibration", "config_held.yml")


def test_committed_held_files_equal_their_generators():
    with open(HELD_URDF, encoding="utf-8") as f:
        assert f.read() == robot.urdf_text(held=True)
    with open(HELD_CONFIG, encoding="utf-8") as f:
        assert f.read() == held.committed_config_text()
    cfg = load_config(HELD_CONFIG)
    assert cfg.problems == []
    assert cfg.data["additional_tfs"] == {"pattern_mount": held.MOUNT}
    pattern = cfg.data["calibration_patterns"]["pattern_1"]
    assert (pattern["parent_link"], pattern["fixed"]) == ("pattern_mount_link", True)
    assert set(cfg.data["sensors"]) == set(robot.SENSOR_FRAMES) - {"hand_camera"}
    assert os.path.samefile(cfg.data["description_path"], HELD_URDF)


def test_the_held_board_moves_with_the_true_arm():
    s = Stream(seed=1, n_stops=3, scenario="held", still_time=3.0, move_time=2.0)
    true = Robot(held.held_urdfs(1)[1])
    for t in (0.5, 3.5, 4.2, 5.5):  # at a stop, moving, moving, the next stop
        joints, T_wp, _ = s.state(t)
        want = true.fk("world", "pattern_link", s.sim.true_joints(joints))
        assert transform_error(T_wp, want)[0] < 1e-9
    _, T_a, _ = s.state(3.5)
    _, T_b, _ = s.state(4.2)
    assert transform_error(T_a, T_b)[0] > 0.005  # it does move
    img = s.depth("rgbd_depth", 0.5)
    assert (img > 0).sum() > 1000


def test_held_ground_truth_names_the_mount(tmp_path):
    s = Stream(seed=2, n_stops=2, scenario="held")
    gt = s.ground_truth(str(tmp_path / "true.urdf"))
    mount = gt["additional_tfs"]["pattern_mount"]
    assert mount["joint"] == "pattern_mount_joint"
    et, er = transform_error(np.array(mount["true"]["matrix"]), np.array(mount["nominal"]["matrix"]))
    assert 0.02 - 1e-9 <= et <= 0.04 + 1e-9 and np.deg2rad(2) - 1e-9 <= er <= np.deg2rad(4) + 1e-9
    true = Robot(s.true_urdf())
    np.testing.assert_allclose(true.joints["pattern_mount_joint"].origin, mount["true"]["matrix"], atol=1e-9)
    assert "pattern_mount_joint" not in Robot(Stream(seed=2, n_stops=2).true_urdf()).joints


def test_a_bad_scenario_is_refused_by_name():
    with pytest.raises(DemoError, match="scenario: expected one of board, held, got 'hand'"):
        Stream(scenario="hand")
