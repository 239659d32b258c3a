"""Depth cameras in the optimiser and the evaluation, on the synthetic robot plus a depth camera
whose noise grows with the square of the depth (testing.depth): ATOM's depth labels (row-major
pixel indices), residuals and their Jacobians, the quadratic noise model, depth -> rgb evaluation."""
import numpy as np
import pytest

from atom_rviz_calibration.geometry import transform_error
from atom_rviz_calibration.optim import (Options, build_problem, calibrate, covariance, evaluate,
                                         evaluate_calibration, initial_state, optimised_dataset, transform_sigmas)
from atom_rviz_calibration.optim.observations import depth_points
from atom_rviz_calibration.testing import make_synthetic
from atom_rviz_calibration.testing.depth import NAME, add_depth_camera, depth_info


def _dataset(n=20, seed=0, **kw):
    ds, clouds, truth = make_synthetic(n, seed=seed, sensors=("world_camera", "hand_camera", "lidar3d"))
    images, true = add_depth_camera(ds, truth, seed, **kw)
    return ds, (lambda c, s: images[c] if s == NAME else clouds[(c, s)]), truth, true, images


def test_depth_labels_are_row_major_pixel_indices():
    """``idx = v * width + u``, as ATOM's depth labels: the point of a labelled index is the pixel's
    back-projection at its depth (uint16 millimetres or float32 metres)."""
    info = depth_info()
    img = np.zeros((info["height"], info["width"]), np.uint16)
    img[37, 101] = 2500
    pts = depth_points(img, info, "test")
    K = np.array(info["K"]).reshape(3, 3)
    idx = 37 * info["width"] + 101
    assert np.allclose(pts[idx], [(101 - K[0, 2]) / K[0, 0] * 2.5, (37 - K[1, 2]) / K[1, 1] * 2.5, 2.5])
    assert np.isnan(pts[idx + 1]).all()
    assert np.allclose(depth_points(img.astype(np.float32) / 1000, info, "test")[idx], pts[idx])


@pytest.mark.parametrize("seed", [0, 1])
def test_depth_camera_recovered_within_its_sigma_and_noise_estimated(seed):
    """3 mm at 1 m (about 2 cm at 2.5 m), stored in millimetres: the depth camera within 5 mm / 0.3 deg,
    its error explained by its sigma, and the noise at 1 m estimated within 15 %."""
    ds, load, truth, true, _ = _dataset(20, seed, noise_at_1m=0.003)
    pb = build_problem(ds, load, Options(noisy_initial_guess=(0.05, 0.05), seed=seed))
    out = calibrate(pb, initial_state(pb))
    assert out.verdict == "converged", out.message
    pb, st = out.problem, out.result.state
    sig = transform_sigmas(pb, covariance(pb, evaluate(pb, st, jac=True))[0])[NAME]
    et, er = transform_error(st.A[NAME], true)
    assert et < 0.005 and np.rad2deg(er) < 0.3, (et, np.rad2deg(er))
    assert et < 3 * sig[0] and er < 3 * sig[1], (et, sig)
    assert out.noise[NAME]["estimated"] == pytest.approx(0.003, rel=0.15)
    assert pb.sensor(NAME).units == "m" and pb.sensor(NAME).noise_scale.max() > 4  # z * |p| at ~2.5 m


def test_constant_depth_noise_model_weights_every_point_alike():
    ds, load, _, _, _ = _dataset(4, 2)
    quad = build_problem(ds, load, Options()).sensor(NAME)
    flat = build_problem(ds, load, Options(depth_noise="constant")).sensor(NAME)
    board = ~quad.is_limit
    z, r = np.abs(quad.points[board, 2]), np.linalg.norm(quad.points[board], axis=1)
    assert np.allclose(quad.noise_scale[board], z * r) and np.all(flat.noise_scale == 1.0)
    assert np.all(quad.noise_scale[quad.is_limit] == 1.0)  # the limit points have their own noise


def test_depth_jacobian_matches_finite_differences():
    from atom_rviz_calibration.optim.state import apply_step
    ds, load, _, _, _ = _dataset(3, 4)
    pb = build_problem(ds, load, Options(sensors=["world_camera", NAME], noisy_initial_guess=(0.03, 0.03), seed=2))
    st = initial_state(pb)
    k = [b.sensor.name for b in evaluate(pb, st, moments=False)].index(NAME)
    b = evaluate(pb, st, jac=True, moments=False)[k]
    idx = pb.layout.atomic[NAME]
    for j, i in enumerate(idx):
        d = np.zeros(pb.layout.n_global)
        d[i] = 1e-6
        fd = (evaluate(pb, apply_step(pb, st, d, None), moments=False)[k].r
              - evaluate(pb, apply_step(pb, st, -d, None), moments=False)[k].r) / 2e-6
        col = b.Jg[:, list(b.gcols).index(i)]
        assert np.allclose(fd, col, atol=1e-5 * max(np.abs(fd).max(), 1e-3) + 1e-6), j


def test_evaluation_depth_to_rgb_drops_after_calibration():
    ds, load, truth, _, _ = _dataset(12, 3, noise_at_1m=0.002)
    pb = build_problem(ds, load, Options())
    out = calibrate(pb, initial_state(pb))
    before = evaluate_calibration(ds, load, truth["sensors"])
    after = evaluate_calibration(optimised_dataset(ds, out.problem, out.result.state), load, truth["sensors"])
    pair = {(p["kind"], p["from"], p["to"]): p for p in after["pairs"]}
    old = {(p["kind"], p["from"], p["to"]): p for p in before["pairs"]}
    key = ("depth-camera", NAME, "world_camera")
    assert key in pair and pair[key]["test_n"] > 100
    assert pair[key]["test_rms_px"] < 0.5 * old[key]["test_rms_px"] and pair[key]["test_rms_px"] < 3.0
    assert after["truth"][NAME]["translation_mm"] < 10.0 < before["truth"][NAME]["translation_mm"]  # 12 collections
