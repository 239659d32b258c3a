"""Optimiser tests on seeded synthetic ground truth (testing.synthetic): recovery, analytic Jacobians
vs finite differences, gauge / unobservability detection, robust loss. No timing assertions."""
import copy

import numpy as np
import pytest

from atom_rviz_calibration.optim import Options, UnobservableError, build_problem, initial_state, solve
from atom_rviz_calibration.optim import covariance, transform_sigmas
from atom_rviz_calibration.optim.residuals import apply_step, evaluate
from atom_rviz_calibration.testing import make_synthetic
from atom_rviz_calibration.geometry import transform_error


def _problem(n=12, seed=0, options=None, **kw):
    ds, clouds, truth = make_synthetic(n, seed=seed, **kw)
    pb = build_problem(ds, lambda c, s: clouds[(c, s)], options or Options())
    return ds, clouds, truth, pb


@pytest.mark.parametrize("seed", [0, 1])
def test_recovers_known_transforms_from_noisy_start(seed):
    opts = Options(noisy_initial_guess=(0.1, np.deg2rad(10)), seed=seed)
    _, _, truth, pb = _problem(20, seed, opts)
    res = solve(pb, initial_state(pb))
    assert res.status == "converged"
    blocks = evaluate(pb, res.state, jac=True, moments=False)
    sig = transform_sigmas(pb, covariance(pb, blocks)[0])
    for s in pb.sensors:
        et, er = transform_error(res.state.A[s.name], truth["sensors"][s.name])
        tol_t, tol_r = (0.002, np.deg2rad(0.1)) if s.is_camera else (0.02, np.deg2rad(0.5))  # lidar2d is weak here
        assert et < tol_t and er < tol_r, (s.name, et, np.rad2deg(er))
        if not s.anchored:  # the error is explained by the predicted sigma (generous: 4 sigma)
            assert et < 4 * sig[s.name][0] and er < 4 * sig[s.name][1], (s.name, et, sig[s.name])
    # final RMS close to the injected noise: 0.5 px per axis, LiDAR point-to-plane below 1 cm
    for b in blocks:
        rms = np.sqrt(np.mean(b.r ** 2)) * b.sensor.sigma
        if b.sensor.is_camera:
            assert 0.4 < rms < 0.6
        else:
            assert rms < 0.012


def _fd_check(pb, state, eps=1e-6):
    blocks = evaluate(pb, state, jac=True, moments=False)
    G, C = pb.layout.n_global, pb.layout.n_local
    for k, b in enumerate(blocks):
        Jg_full = np.zeros((len(b.r), G))
        Jg_full[:, b.gcols] = b.Jg
        for i in range(G):
            d = np.zeros(G)
            d[i] = eps
            rp = evaluate(pb, apply_step(pb, state, d, None), jac=False, moments=False)[k].r
            rm = evaluate(pb, apply_step(pb, state, -d, None), jac=False, moments=False)[k].r
            fd = (rp - rm) / (2 * eps)
            scale = max(np.abs(fd).max(), np.abs(Jg_full[:, i]).max(), 1e-3)
            assert np.allclose(fd, Jg_full[:, i], atol=1e-5 * scale + 1e-6), (b.sensor.name, pb.layout.names[i])
        if b.Jl is None:
            continue
        for j in range(6):
            dl = np.zeros((C, 6))
            dl[:, j] = eps
            rp = evaluate(pb, apply_step(pb, state, np.zeros(G), dl), jac=False, moments=False)[k].r
            rm = evaluate(pb, apply_step(pb, state, np.zeros(G), -dl), jac=False, moments=False)[k].r
            fd = (rp - rm) / (2 * eps)
            scale = max(np.abs(fd).max(), 1e-3)
            assert np.allclose(fd, b.Jl[:, j], atol=1e-5 * scale + 1e-6), (b.sensor.name, "pattern", j)


@pytest.mark.parametrize("oi,fixed", [(False, False), (True, False), (False, True)])
def test_analytic_jacobian_matches_finite_differences(oi, fixed):
    """Every residual type (rgb reprojection, lidar3d plane + border, lidar2d) and parameter kind."""
    opts = Options(optimize_intrinsics=oi, noisy_initial_guess=(0.05, 0.05), seed=3)
    _, _, _, pb = _problem(3, 5, opts, fixed_pattern=fixed)
    kinds = {s.modality for s in pb.sensors}
    assert kinds == {"rgb", "lidar3d", "lidar2d"}
    assert any(s.is_limit.any() for s in pb.sensors if not s.is_camera)
    _fd_check(pb, initial_state(pb))


@pytest.mark.parametrize("fixed", [False, True])
def test_moment_normal_equations_equal_the_per_point_ones(fixed):
    """The LiDAR plane residuals summarised by point moments give exactly the per-point sums."""
    from atom_rviz_calibration.optim import normal
    opts = Options(noisy_initial_guess=(0.05, 0.05), seed=4, lidar_residual="plane_weighted")
    _, _, _, pb = _problem(4, 6, opts, fixed_pattern=fixed)
    st = initial_state(pb)
    from atom_rviz_calibration.optim.residuals import reweight
    reweight(pb, st)  # non-trivial range weights
    assert pb.sensor("lidar3d").w.max() > 1.01
    G, C = pb.layout.n_global, pb.layout.n_local
    a = normal.build(evaluate(pb, st, jac=True, moments=True), G, C)
    b = normal.build(evaluate(pb, st, jac=True, moments=False), G, C)
    for name in ("Hgg", "gg", "Hgl", "Hll", "gl"):
        x, y = getattr(a, name), getattr(b, name)
        assert np.allclose(x, y, rtol=1e-9, atol=1e-9 * np.abs(y).max(initial=1.0)), name
    ca, cb = normal.cost(evaluate(pb, st, moments=True)), normal.cost(evaluate(pb, st, moments=False))
    assert abs(ca - cb) < 1e-9 * cb


@pytest.mark.parametrize("model", ["rational_polynomial", "equidistant"])
def test_other_camera_models_jacobian(model):
    ds, clouds, _ = make_synthetic(2, seed=2, sensors=("world_camera", "hand_camera"))
    for s in ds["sensors"].values():
        s["camera_info"] = dict(s["camera_info"], distortion_model=model,
                                D=[0.01, -0.002, 0.0005, 0.0001, 0, 0, 0, 0][:8 if model != "equidistant" else 4])
    pb = build_problem(ds, None, Options(optimize_intrinsics=True))
    _fd_check(pb, initial_state(pb))


def test_fixed_pattern_recovery():
    opts = Options(noisy_initial_guess=(0.05, np.deg2rad(5)), seed=1)
    _, _, truth, pb = _problem(10, 4, opts, fixed_pattern=True, sensors=("world_camera", "hand_camera"))
    assert pb.pattern_fixed and pb.layout.n_local == 0
    res = solve(pb, initial_state(pb))
    et, er = transform_error(res.state.A["hand_camera"], truth["sensors"]["hand_camera"])
    assert et < 0.003 and er < np.deg2rad(0.2)
    et, er = transform_error(res.state.B[0], truth["pattern"][0])
    assert et < 0.003


def test_unanchored_static_sensors_are_reported_unobservable():
    """world_camera and lidar3d both on the static tripod, nothing anchored, pattern free per
    collection: moving both sensors and every board together changes no residual."""
    ds, clouds, _ = make_synthetic(6, seed=0, sensors=("world_camera", "lidar3d"))
    ds["calibration_config"]["anchored_sensor"] = None
    pb = build_problem(ds, lambda c, s: clouds[(c, s)], Options())
    with pytest.raises(UnobservableError, match="world_camera|lidar3d") as info:
        solve(pb, initial_state(pb))
    assert info.value.directions
    assert "anchored_sensor" in str(info.value)


def test_lidar2d_seeing_one_board_is_unobservable_and_named():
    """One collection: a single 2D scan line on a single board leaves the 2D LiDAR's pose free
    (e.g. sliding along the line); the error names that sensor."""
    ds, _, _ = make_synthetic(1, seed=0, sensors=("world_camera", "lidar2d"))
    pb = build_problem(ds, None, Options())
    with pytest.raises(UnobservableError, match="lidar2d") as info:
        solve(pb, initial_state(pb))
    assert all(block == "lidar2d" for block, _ in info.value.directions)


def test_robust_loss_downweights_an_outlier_collection():
    ds, clouds, truth = make_synthetic(16, seed=7, sensors=("world_camera", "hand_camera"))
    bad = copy.deepcopy(ds)
    lab = bad["collections"]["003"]["labels"]["pattern_1"]["hand_camera"]
    for p in lab["idxs"]:
        p["x"] += 25.0  # a mislabelled collection: every corner 25 px off
    errs = {}
    for loss in ("linear", "huber"):
        pb = build_problem(bad, None, Options(loss=loss, f_scale=2.0))
        res = solve(pb, initial_state(pb))
        errs[loss] = transform_error(res.state.A["hand_camera"], truth["sensors"]["hand_camera"])
        if loss == "huber":
            from atom_rviz_calibration.optim.report import per_collection
            _, outliers = per_collection(pb, evaluate(pb, res.state, moments=False))
            assert outliers and {o["collection"] for o in outliers} == {"003"}
    assert errs["huber"][0] < 0.5 * errs["linear"][0]
    assert errs["huber"][0] < 0.003


def test_atom_style_baseline_solves_the_same_problem():
    from atom_rviz_calibration.optim.baseline import solve_atom_style
    opts = Options(noisy_initial_guess=(0.02, 0.02), seed=2)
    _, _, truth, pb = _problem(5, 8, opts, sensors=("world_camera", "hand_camera", "lidar3d"))
    state, info = solve_atom_style(pb, initial_state(pb))
    assert info["nfev"] > 1 and info["status"] > 0
    et, _ = transform_error(state.A["hand_camera"], truth["sensors"]["hand_camera"])
    assert et < 0.01


def test_scipy_with_the_analytic_jacobian_reaches_the_same_optimum():
    from atom_rviz_calibration.optim.baseline import solve_scipy_analytic
    opts = Options(noisy_initial_guess=(0.05, 0.1), seed=2)
    _, _, _, pb = _problem(5, 9, opts)
    ours = solve(pb, initial_state(pb))
    state, info = solve_scipy_analytic(pb, initial_state(pb))
    for s in pb.sensors:
        et, er = transform_error(state.A[s.name], ours.state.A[s.name])
        assert et < 2e-4 and er < 1e-4, (s.name, et, er)


def test_initial_pattern_pose_from_the_lidar_plane_when_no_camera_sees_it():
    from atom_rviz_calibration.optim.initial import initial_state as init
    ds, clouds, truth = make_synthetic(4, seed=12, sensors=("lidar3d", "world_camera"))
    pb = build_problem(ds, lambda c, s: clouds[(c, s)], Options(sensors=["lidar3d", "world_camera"]))
    pb.sensors = [s for s in pb.sensors if s.name == "lidar3d"]  # as if no camera saw the board
    st = init(pb)
    for c in range(len(pb.collections)):
        n_est, n_true = st.B[c][:3, 2], truth["pattern"][c][:3, 2]
        assert np.degrees(np.arccos(np.clip(n_est @ n_true, -1, 1))) < 3.0
        centre = np.array([0.4, 0.3, 0.0])  # the board's centre in the pattern frame (9x7 corners, 0.1 m)
        p_est = st.B[c][:3, :3] @ centre + st.B[c][:3, 3]
        p_true = truth["pattern"][c][:3, :3] @ centre + truth["pattern"][c][:3, 3]
        assert np.linalg.norm(p_est - p_true) < 0.2  # rough: the rings cover part of the board


def _depth_dataset(n=4, seed=21):
    """The synthetic robot plus a depth camera next to the world camera (uint16 mm images)."""
    from atom_rviz_calibration.testing import synthetic as sy
    from atom_rviz_calibration.geometry import invert, perturb, trans_quat_from_matrix, transform
    ds, clouds, truth = make_synthetic(n, seed=seed, sensors=("world_camera", "hand_camera"))
    rng = np.random.default_rng(seed)
    nominal = transform(t=[0.0, 0.1, 0.1])
    true = perturb(nominal, 0.03, 0.05, rng)
    info = dict(sy.INFO, D=[0.0] * 5, height=120, width=160, K=[150.0, 0, 80.0, 0, 150.0, 60.0, 0, 0, 1])
    K = np.array(info["K"]).reshape(3, 3)
    from atom_rviz_calibration.geometry import Pattern
    pattern = Pattern(sy.PATTERN)
    images = {}
    v, u = np.indices((120, 160))
    rays = np.column_stack([(u.ravel() - K[0, 2]) / K[0, 0], (v.ravel() - K[1, 2]) / K[1, 1], np.ones(u.size)])
    for i, (c, col) in enumerate(sorted(ds["collections"].items())):
        T_cam_b = invert(transform(t=[0, 0, 1.2]) @ true @ transform(sy.OPTICAL)) @ truth["pattern"][i]
        n_, d_ = T_cam_b[:3, 2], T_cam_b[:3, 2] @ T_cam_b[:3, 3]
        z = d_ / (rays @ n_)
        X = (rays * z[:, None] - T_cam_b[:3, 3]) @ T_cam_b[:3, :3]
        on = (z > 0) & pattern.contains(X[:, :2])
        img = np.where(on, np.round(z * 1000), 0).astype(np.uint16).reshape(120, 160)
        images[c] = img
        mask = on.reshape(120, 160)
        inner = mask.copy()
        inner[1:-1, 1:-1] = mask[1:-1, 1:-1] & mask[:-2, 1:-1] & mask[2:, 1:-1] & mask[1:-1, :-2] & mask[1:-1, 2:]
        border = mask & ~inner
        col["labels"]["pattern_1"]["depth_camera"] = {
            "detected": bool(mask.any()), "idxs": np.flatnonzero(mask.ravel())[::3].tolist(),
            "idxs_limit_points": np.flatnonzero(border.ravel()).tolist()}
        col["data"]["depth_camera"] = {"data_file": f"depth_{c}.png", "height": 120, "width": 160}
        t, q = trans_quat_from_matrix(nominal)
        col["transforms"]["tripod_top-depth_camera_link"] = {"trans": t.tolist(), "quat": q.tolist(),
                                                             "parent": "tripod_top", "child": "depth_camera_link"}
        t, q = trans_quat_from_matrix(transform(sy.OPTICAL))
        col["transforms"]["depth_camera_link-depth_optical"] = {"trans": t.tolist(), "quat": q.tolist()}
    chain = ["world-base_link", "base_link-tripod_top", "tripod_top-depth_camera_link",
             "depth_camera_link-depth_optical"]
    ds["sensors"]["depth_camera"] = {"_name": "depth_camera", "modality": "depth", "parent": "depth_optical",
                                     "calibration_parent": "tripod_top", "calibration_child": "depth_camera_link",
                                     "camera_info": info, "chain": [{"key": k} for k in chain]}
    return ds, images, true


def test_depth_sensor_recovery():
    ds, images, true = _depth_dataset()
    pb = build_problem(ds, lambda c, s: images[c], Options(sensor_sigma={"depth_camera": 0.002}))
    assert pb.sensor("depth_camera").units == "m"
    res = solve(pb, initial_state(pb))
    et, er = transform_error(res.state.A["depth_camera"], true)
    assert et < 0.004 and er < np.deg2rad(0.3), (et, np.rad2deg(er))


@pytest.mark.parametrize("model,d", [("plumb_bob", [-0.05, 0.02, 0.0005, -0.0003, 0.001]),
                                     ("rational_polynomial", [0.01, -0.002, 0.0005, 1e-4, 0.001, 0.002, -0.001, 5e-4])])
def test_numpy_projection_equals_opencv(model, d):
    import cv2
    from atom_rviz_calibration.optim import camera as cam
    rng = np.random.default_rng(0)
    P = np.column_stack([rng.uniform(-1, 1, 40), rng.uniform(-1, 1, 40), rng.uniform(1, 3, 40)])
    vec = np.r_[600.0, 610.0, 320.0, 240.0, d]
    uv, Jp, Jk = cam.project(P, model, vec, jacobian=True)
    ref, J = cv2.projectPoints(P.reshape(-1, 1, 3), np.zeros(3), np.zeros(3), cam.camera_matrix(vec), vec[4:])
    J = J.reshape(40, 2, -1)
    assert np.allclose(uv, ref.reshape(-1, 2), atol=1e-9)
    assert np.allclose(Jp, J[:, :, 3:6], atol=1e-9) and np.allclose(Jk, J[:, :, 6:6 + len(vec)], atol=1e-9)


def test_collections_seen_by_the_2d_lidar_only_are_reported_not_fatal():
    ds, clouds, truth = make_synthetic(8, seed=3, sensors=("world_camera", "hand_camera", "lidar2d"))
    for c in ("002", "005"):
        for cam in ("world_camera", "hand_camera"):
            ds["collections"][c]["labels"]["pattern_1"][cam] = {"detected": False, "idxs": []}
    pb = build_problem(ds, None, Options(use_incomplete_collections=True))
    res = solve(pb, initial_state(pb))
    assert res.status == "converged"
    assert res.warnings and "002" in res.warnings[0] and "005" in res.warnings[0]
