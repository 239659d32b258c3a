"""LiDAR labelling against the ray caster's truth: precision and recall >= 95 %, limit points,
the seed follows the board; bad input gives detected False, never an exception."""
import numpy as np
import pytest

from atom_rviz_calibration.demo.lidar import LIDAR2D
from atom_rviz_calibration.demo.scenario import scenario
from atom_rviz_calibration.demo.sim import DemoSim
from atom_rviz_calibration.collect.labelling import label_scan
from atom_rviz_calibration.collect.labelling import label_cloud, rings_from_elevation

SIM = DemoSim(0)
STOPS = scenario(16, 0, SIM.pattern)


def _pr(got, truth):
    got, truth = set(got), set(np.flatnonzero(truth))
    tp = len(got & truth)
    return tp / max(len(got), 1), tp / max(len(truth), 1)


@pytest.mark.parametrize("use_rings", [True, False])
def test_lidar3d_precision_recall(use_rings):
    precision, recall = [], []
    for i, stop in enumerate(STOPS):
        c = SIM.cloud(stop.joints, stop.T_world_pattern, 0.01, np.random.default_rng(i))
        seed = SIM.board_centre("lidar3d", stop.joints, stop.T_world_pattern) + [0.05, -0.05, 0.03]
        res = label_cloud(c["points"], c["ring"] if use_rings else None, seed, SIM.pattern)
        assert res["detected"], stop.kind
        p, r = _pr(res["idxs"], c["on_board"])
        precision.append(p)
        recall.append(r)
        assert set(res["idxs_limit_points"]) <= set(res["idxs"])
        rings = c["ring"][res["idxs"]]
        assert len(res["idxs_limit_points"]) <= 2 * len(np.unique(rings))
        assert len(res["idxs_limit_points"]) >= len(np.unique(rings))
        # the new seed is on the board, near its centre
        board = c["points"][res["idxs"]].astype(float)
        assert np.linalg.norm(np.array(res["centre"]) - board.mean(axis=0)) < 1e-6
        n = np.array(res["plane"][:3])
        assert abs(np.linalg.norm(n) - 1) < 1e-9
        assert np.abs(board @ n + res["plane"][3]).max() < 0.05
    print(f"lidar3d rings={use_rings}: precision {np.mean(precision):.4f} (min {min(precision):.4f}), "
          f"recall {np.mean(recall):.4f} (min {min(recall):.4f})")
    assert min(precision) >= 0.95 and min(recall) >= 0.95


def test_rings_from_elevation_recovers_rings():
    s = STOPS[0]
    c = SIM.cloud(s.joints, s.T_world_pattern, 0.0)
    est = rings_from_elevation(c["points"].astype(float))
    np.testing.assert_array_equal(est, c["ring"])


def test_lidar2d_precision_recall():
    precision, recall, n = [], [], 0
    for i, stop in enumerate(STOPS):
        scan = SIM.scan(stop.joints, stop.T_world_pattern, 0.01, np.random.default_rng(i))
        if scan["on_board"].sum() < 5:
            continue
        seed = SIM.board_centre("lidar2d", stop.joints, stop.T_world_pattern)
        res = label_scan(scan["ranges"], LIDAR2D["angle_min"], LIDAR2D["angle_increment"], seed, SIM.pattern,
                         range_max=LIDAR2D["range_max"])
        assert res["detected"]
        assert res["idxs_limit_points"] == [res["idxs"][0], res["idxs"][-1]]
        assert len(res["centre"]) == 3
        p, r = _pr(res["idxs"], scan["on_board"])
        precision.append(p)
        recall.append(r)
        n += 1
    print(f"lidar2d: {n} scans, precision {np.mean(precision):.4f}, recall {np.mean(recall):.4f}")
    assert n >= 10 and min(precision) >= 0.95 and min(recall) >= 0.95


def test_bad_inputs_give_not_detected():
    p = SIM.pattern
    s = STOPS[0]
    c = SIM.cloud(s.joints, s.T_world_pattern, 0.01, np.random.default_rng(0))
    assert label_cloud(np.zeros((0, 3)), None, [1, 0, 0], p)["detected"] is False
    assert label_cloud(c["points"], c["ring"], [50.0, 50.0, 50.0], p)["detected"] is False
    assert label_cloud(c["points"], c["ring"], [np.nan, 0, 0], p)["detected"] is False
    nan_cloud = np.full((100, 3), np.nan)
    assert label_cloud(nan_cloud, None, [1, 0, 0], p)["detected"] is False
    # a seed on the floor (a big plane, larger than the board): rejected
    floor = SIM.sensor_pose("lidar3d", s.joints)
    seed_floor = (np.linalg.inv(floor) @ [0.6, 0.9 - 0.9, 0.0, 1.0])[:3]
    assert label_cloud(c["points"], c["ring"], seed_floor, p)["detected"] is False
    a0, inc = LIDAR2D["angle_min"], LIDAR2D["angle_increment"]
    assert label_scan([], a0, inc, [1, 0], p)["detected"] is False
    assert label_scan(np.full(100, np.inf), a0, inc, [1, 0], p)["detected"] is False
    scan = SIM.scan(s.joints, s.T_world_pattern, 0.01, np.random.default_rng(0))
    assert label_scan(scan["ranges"], a0, inc, [0.0, 15.0], p)["detected"] is False
    assert label_scan(scan["ranges"], a0, inc, [1.0], p)["detected"] is False


@pytest.mark.parametrize("seed", [0, 1, 4])
def test_default_seed_finds_the_board_not_the_floor(seed):
    """collect_data's default seed (2, 0, 0) at the first stop sits between the board and the
    floor: the floor (larger than the board) is set aside, the whole board is found."""
    sim = DemoSim(seed)
    stop = scenario(1, seed, sim.pattern)[0]
    c = sim.cloud(stop.joints, stop.T_world_pattern, 0.01, np.random.default_rng(0))
    res = label_cloud(c["points"], c["ring"], [2.0, 0.0, 0.0], sim.pattern)
    assert res["detected"]
    p, r = _pr(res["idxs"], c["on_board"])
    assert p >= 0.95 and r >= 0.95, (p, r)
    a0, inc = LIDAR2D["angle_min"], LIDAR2D["angle_increment"]
    scan = sim.scan(stop.joints, stop.T_world_pattern, 0.01, np.random.default_rng(0))
    res2 = label_scan(scan["ranges"], a0, inc, [2.0, 0.0, 0.0], sim.pattern)
    assert res2["detected"] and _pr(res2["idxs"], scan["on_board"]) == (1.0, 1.0)
