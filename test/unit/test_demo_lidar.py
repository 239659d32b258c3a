"""LiDAR ray casters: board points on the true board plane within the range noise, scan ranges
equal an independent analytic ray cast, rings and geometry of the VLP-16-like sweep."""
import numpy as np

from atom_rviz_calibration.geometry import transforms as tf
from atom_rviz_calibration.demo import lidar, robot
from atom_rviz_calibration.demo.config import demo_pattern
from atom_rviz_calibration.demo.scenario import scenario
from atom_rviz_calibration.demo.sim import DemoSim

SIM = DemoSim(0)
STOPS = scenario(12, 0, SIM.pattern)


def test_board_points_on_true_plane_within_noise():
    sigma = 0.01
    for i, stop in enumerate(STOPS):
        c = SIM.cloud(stop.joints, stop.T_world_pattern, sigma, np.random.default_rng(i))
        pts = c["points"][c["on_board"]].astype(float)
        assert len(pts) > 100, stop.kind
        T = tf.invert(stop.T_world_pattern) @ SIM.sensor_pose("lidar3d", stop.joints)
        local = tf.transform_points(T, pts)
        dz = np.abs(local[:, 2])  # along-ray Gaussian noise, projected on the normal
        assert np.mean(dz < 3 * sigma) >= 0.99 and dz.max() < 5 * sigma
        assert np.sqrt(np.mean(dz ** 2)) <= 1.1 * sigma
        assert np.all(SIM.pattern.contains(local, margin=5 * sigma))
        assert set(np.unique(c["ring"])) <= set(range(16))
        zero = SIM.cloud(stop.joints, stop.T_world_pattern, 0.0)
        lz = tf.transform_points(T, zero["points"][zero["on_board"]].astype(float))
        assert np.abs(lz[:, 2]).max() < 1e-5  # float32 points


def test_sweep_geometry():
    dirs, rings = lidar.lidar3d_directions()
    assert dirs.shape == (16 * 1800, 3) and rings.shape == (16 * 1800,)
    el = np.degrees(np.arcsin(dirs[:, 2]))
    np.testing.assert_allclose([el.min(), el.max()], [-15, 15], atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(dirs, axis=1), 1.0)
    assert rings[:16].tolist() == list(range(16))  # azimuth-major


def test_scan_ranges_equal_analytic_ray_cast():
    """Independent per-beam ray/rectangle intersection (a slow reference loop over beams)."""
    p = SIM.pattern
    ang = lidar.lidar2d_angles()
    assert len(ang) == 1081
    for stop in STOPS[:6]:
        T = SIM.sensor_pose("lidar2d", stop.joints)
        scan = SIM.scan(stop.joints, stop.T_world_pattern, 0.0)
        Tpl = tf.invert(stop.T_world_pattern) @ T
        n_board = 0
        for k, a in enumerate(ang):
            o = Tpl[:3, 3]
            d = Tpl[:3, :3] @ [np.cos(a), np.sin(a), 0.0]
            if abs(d[2]) < 1e-12:
                continue
            t = -o[2] / d[2]
            x = o + t * d
            if t > 0 and p.contains(x[None])[0]:
                if scan["on_board"][k]:
                    assert abs(scan["ranges"][k] - t) < 1e-5
                    n_board += 1
                else:  # something nearer hides the board
                    assert scan["ranges"][k] < t
            else:
                assert not scan["on_board"][k]
        assert n_board == scan["on_board"].sum()


def test_scene_hits_floor_and_walls():
    scene = lidar.Scene(room=(-5, 5, -5, 5, 0, 3), boxes=[(1, 2, -0.5, 0.5, 0, 1)])
    T_far = tf.transform(t=[100, 100, 100])  # board out of the way
    o = np.array([0.0, 0.0, 1.0])
    dirs = np.array([[0, 0, -1.0], [1, 0, 0], [0, 1, 0], [0.0, 0, 1], [1, 0, -0.25]])
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    t, hit = lidar.cast_rays(o, dirs, scene, T_far, demo_pattern())
    np.testing.assert_allclose(t[:4], [1.0, 1.0, 5.0, 2.0])
    assert hit.tolist()[:4] == [lidar.FLOOR, 3, lidar.ROOM, lidar.ROOM]
    np.testing.assert_allclose(t[4], np.hypot(1.0, 0.25))  # the box's front face at x = 1
    assert hit[4] == 3


def test_noise_is_seeded():
    s = STOPS[0]
    a = SIM.cloud(s.joints, s.T_world_pattern, 0.01, np.random.default_rng(3))
    b = SIM.cloud(s.joints, s.T_world_pattern, 0.01, np.random.default_rng(3))
    np.testing.assert_array_equal(a["points"], b["points"])
    scan = SIM.scan(s.joints, s.T_world_pattern, 0.01, np.random.default_rng(3))
    assert np.all(np.isfinite(scan["ranges"]) | ~scan["on_board"])
    assert scan["ranges"].dtype == np.float32 and robot.LIDAR2D["range_max"] == 20.0
