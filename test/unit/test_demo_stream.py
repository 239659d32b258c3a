"""Simulator stream (pure Python part of the simulator node): stops held still, smooth motion
between them, seeded noise, ground truth of every stop."""
import numpy as np

from atom_rviz_calibration.geometry import transforms as tf
from atom_rviz_calibration.demo import robot
from atom_rviz_calibration.demo.stream import Stream


def test_timeline_holds_and_moves():
    s = Stream(seed=2, n_stops=3, still_time=3.0, move_time=2.0, loop=True)
    j0, T0, k0 = s.state(0.5)
    j1, T1, k1 = s.state(2.9)
    assert k0 == k1 == 0 and j0 == j1 and np.array_equal(T0, T1)
    _, Tm, km = s.state(4.0)  # moving from stop 0 to stop 1
    assert km is None
    dt0, _ = tf.transform_error(Tm, s.stops[0].T_world_pattern)
    dt1, _ = tf.transform_error(Tm, s.stops[1].T_world_pattern)
    assert dt0 > 0 and dt1 > 0
    _, T5, k5 = s.state(5.01)
    assert k5 == 1 and np.array_equal(T5, s.stops[1].T_world_pattern)
    assert s.state(15.5)[2] == 0  # looped
    once = Stream(seed=2, n_stops=3, loop=False)
    assert once.state(100.0)[2] == 2


def test_stream_is_seeded_and_complete(tmp_path):
    a, b = Stream(seed=4, n_stops=2), Stream(seed=4, n_stops=2)
    for t in (0.5, 1.0, 3.7):
        np.testing.assert_array_equal(a.image("hand_camera", t), b.image("hand_camera", t))
        np.testing.assert_array_equal(a.cloud(t)["points"], b.cloud(t)["points"])
    img1, img2 = a.image("world_camera", 0.2), a.image("world_camera", 0.3)  # same stop, fresh noise
    assert img1.shape == (480, 640, 3) and not np.array_equal(img1, img2)
    assert np.abs(img1.astype(float) - img2).mean() < 5
    names, pos = a.joint_state(0.0)
    assert names == list(robot.ARM_JOINTS) and len(pos) == len(names)
    scan = a.scan(0.0)
    assert len(scan["ranges"]) == 1081 and scan["on_board"].sum() > 5
    gt = a.ground_truth(str(tmp_path / "true.urdf"))
    assert len(gt["stops"]) == 2 and gt["true_urdf"].endswith("true.urdf")
    assert gt["stops"][1]["t_start"] == 5.0 and gt["stops"][1]["t_end"] == 8.0
    np.testing.assert_allclose(gt["stops"][0]["T_world_pattern"]["matrix"], a.stops[0].T_world_pattern)
    assert set(gt["sensors"]) == set(robot.ATOMIC_JOINTS)


def test_still_sweeps_get_fresh_noise_along_the_rays():
    s = Stream(seed=1, n_stops=2, range_noise=0.01)
    a, b = s.cloud(0.5), s.cloud(0.6)  # same stop: same rays, new noise
    np.testing.assert_array_equal(a["ring"], b["ring"])
    pa, pb = a["points"].astype(float), b["points"].astype(float)
    ra, rb = np.linalg.norm(pa, axis=1), np.linalg.norm(pb, axis=1)
    np.testing.assert_allclose(pa / ra[:, None], pb / rb[:, None], atol=1e-5)  # along each ray
    assert 0.012 < np.std(ra - rb) < 0.016  # difference of two 1 cm noises: sqrt(2) cm
    clean = s.sim.cloud(s.stops[0].joints, s.stops[0].T_world_pattern, 0.0)
    assert abs(np.std(ra - np.linalg.norm(clean["points"], axis=1)) - 0.01) < 0.001
