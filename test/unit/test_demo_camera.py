"""Camera renderer + corner detector: rendered corners are found at their exact projections,
and the ChArUco id mapping matches patterns.py."""
import numpy as np
import pytest

from atom_rviz_calibration.geometry import transforms as tf
from atom_rviz_calibration.demo import robot
from atom_rviz_calibration.demo.camera import CameraRenderer, board_texture
from atom_rviz_calibration.demo.config import demo_pattern
from atom_rviz_calibration.demo.scenario import scenario
from atom_rviz_calibration.demo.sim import DemoSim
from atom_rviz_calibration.collect.labelling import LabellingError
from atom_rviz_calibration.collect.labelling import aruco_dictionary, charuco_board, detect_corners

K, D, W, H = robot.camera_matrix("hand_camera")


def _errors(result, uv):
    ids = np.array([c["id"] for c in result["idxs"]])
    xy = np.array([[c["x"], c["y"]] for c in result["idxs"]])
    return ids, np.linalg.norm(xy - uv[ids], axis=1)


def test_opencv_charuco_ids_match_patterns_frame():
    """Every OpenCV corner maps to one patterns.py corner, and the drawn board's corners land there."""
    p = demo_pattern("charuco")
    board = charuco_board(p)
    assert sorted(board.corner_ids[board.corner_ids >= 0].tolist()) == list(range(p.n_corners))
    # and the drawn texture puts corner 0 where the mapping A says (detected in the flat texture)
    tex, A = board_texture(p, px_per_square=40)
    res = detect_corners(tex, p)
    assert res["detected"]
    ids = np.array([c["id"] for c in res["idxs"]])
    xy = np.array([[c["x"], c["y"], 1.0] for c in res["idxs"]])
    metres = xy @ A.T
    np.testing.assert_allclose(metres[:, :2], p.corners[ids, :2], atol=0.06 / 40 * 0.2)


@pytest.mark.parametrize("pattern_type", ["charuco", "chessboard"])
def test_rendered_corners_at_projections(pattern_type):
    """Zero noise, the scenario's poses: RMS <= 0.1 px over all detected corners."""
    sim = DemoSim(0, pattern_type)
    errs, n_images = [], 0
    for stop in scenario(8, 0, sim.pattern):
        for cam in robot.CAMERAS:
            uv, ok = sim.exact_corners(cam, stop.joints, stop.T_world_pattern)
            if ok.sum() < sim.pattern.n_corners * (1.0 if pattern_type == "chessboard" else 0.5):
                continue
            img = sim.image(cam, stop.joints, stop.T_world_pattern, noise=0.0)
            res = detect_corners(img, sim.pattern, *robot.camera_matrix(cam)[:2])
            assert res["detected"], (cam, stop.kind)
            ids, e = _errors(res, uv)
            assert np.all(ok[ids])
            errs.append(e)
            n_images += 1
    e = np.concatenate(errs)
    rms = float(np.sqrt(np.mean(e ** 2)))
    print(f"{pattern_type}: {n_images} images, {len(e)} corners, RMS {rms:.4f} px, max {e.max():.3f} px")
    assert n_images >= 8
    assert rms <= 0.1
    assert e.max() < 0.75  # single corners on boards seen at up to 60 degrees


def test_chessboard_order_is_canonical_under_rotation():
    """A chessboard seen upside down still gets patterns.py ids (colour + handedness rule)."""
    p = demo_pattern("chessboard")
    r = CameraRenderer(K, D, W, H, p)
    for roll in (0.0, np.pi, np.pi / 2 + 0.2):
        T = tf.matrix_from_rotvec_trans([0, 0, roll], [0, 0, 1.0])
        centre = np.array([(p.extent[0] + p.extent[1]) / 2, (p.extent[2] + p.extent[3]) / 2, 0])
        T[:3, 3] -= T[:3, :3] @ centre
        res = detect_corners(r.render(T, noise=0.0), p, K, D)
        assert res["detected"]
        _, e = _errors(res, r.exact_corners(T)[0])
        assert e.max() < 0.3, roll


def test_distortion_supported():
    p = demo_pattern("charuco")
    Dd = np.array([-0.2, 0.05, 0.001, -0.001, 0.0])
    r = CameraRenderer(K, Dd, W, H, p)
    T = tf.matrix_from_rotvec_trans([0.2, -0.3, 0.1], [-0.3, -0.2, 0.9])
    res = detect_corners(r.render(T, noise=0.0), p, K, Dd)
    assert res["detected"]
    _, e = _errors(res, r.exact_corners(T)[0])
    assert np.sqrt(np.mean(e ** 2)) < 0.2


def test_noise_is_seeded_and_bad_images_rejected():
    p = demo_pattern("charuco")
    r = CameraRenderer(K, D, W, H, p)
    T = tf.matrix_from_rotvec_trans([0, 0, 0], [-0.3, -0.2, 1.0])
    a = r.render(T, 2.0, np.random.default_rng(1))
    b = r.render(T, 2.0, np.random.default_rng(1))
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, r.render(T, 2.0, np.random.default_rng(2)))
    blank = np.full((H, W, 3), 128, np.uint8)
    assert detect_corners(blank, p, K, D) == {"detected": False, "idxs": []}
    assert detect_corners(blank[..., 0], demo_pattern("chessboard"))["detected"] is False
    # board seen from behind: not detected
    back = tf.matrix_from_rotvec_trans([np.pi, 0, 0], [-0.3, 0.2, 1.0])
    assert detect_corners(r.render(back, 0.0), p, K, D)["detected"] is False
    with pytest.raises(LabellingError, match="shape"):
        detect_corners(np.zeros((4, 4, 4, 4), np.uint8), p)
    with pytest.raises(LabellingError, match="DICT_9X9"):
        aruco_dictionary("DICT_9X9_1")
