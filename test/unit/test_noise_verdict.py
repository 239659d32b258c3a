"""Noise estimation (variance components), the gross-residual rule and the rejection bookkeeping,
on seeded synthetic ground truth (testing.synthetic)."""
import numpy as np
import pytest

from atom_rviz_calibration.optim import Options, build_problem, calibrate, covariance, initial_state, solve
from atom_rviz_calibration.optim import normal, noise, transform_sigmas
from atom_rviz_calibration.optim import verdict as vd
from atom_rviz_calibration.optim.residuals import evaluate
from atom_rviz_calibration.optim.subset import sliced_state, without
from atom_rviz_calibration.geometry import transform_error
from atom_rviz_calibration.testing import make_synthetic


def _problem(n=10, seed=0, options=None, **kw):
    ds, clouds, truth = make_synthetic(n, seed=seed, **kw)
    return build_problem(ds, lambda c, s: clouds[(c, s)], options or Options()), truth


def _dense(pb, blocks):
    """(J (m, p), noise component per row) of per-point blocks, pattern poses as columns after the globals."""
    lay = pb.layout
    p = lay.n_global + 6 * lay.n_local
    rows, names = [], []
    for b in blocks:
        J = np.zeros((len(b.r), p))
        J[:, b.gcols] = b.Jg
        if b.Jl is not None:
            for i, c in enumerate(b.ci):
                J[i, lay.n_global + 6 * c: lay.n_global + 6 * c + 6] = b.Jl[i]
        rows.append(J)
        lim = b.limit if b.limit is not None else np.zeros(len(b.r), bool)
        names += [f"{b.sensor.name}/{'limit' if x else 'main'}" for x in lim]
    return np.vstack(rows), np.array(names)


@pytest.mark.parametrize("fixed", [False, True])
def test_redundancy_is_each_sensors_share_of_the_hat_matrix_trace(fixed):
    pb, _ = _problem(5, 2, Options(lidar_residual="plane"), fixed_pattern=fixed,
                     sensors=("world_camera", "hand_camera", "lidar3d"))
    st = solve(pb, initial_state(pb)).state
    blocks = evaluate(pb, st, jac=True, moments=False)
    red = noise.redundancy(pb, blocks)
    J, names = _dense(pb, blocks)
    H = J.T @ J
    Hinv = np.linalg.pinv(H, rcond=1e-12, hermitian=True)
    assert set(red) == {(s, k) for s in ("world_camera", "hand_camera", "lidar3d") for k in ("main", "limit")
                        if s == "lidar3d" or k == "main"}
    for key in red:
        Jk = J[names == "/".join(key)]
        want = len(Jk) - np.trace(Hinv @ (Jk.T @ Jk))
        assert red[key] == pytest.approx(want, rel=1e-6), key
    rank = np.linalg.matrix_rank(H)
    assert sum(red.values()) == pytest.approx(len(J) - rank, rel=1e-6)
    # the moment blocks (linear loss) give the same figures as the per-point rows
    red_m = noise.redundancy(pb, evaluate(pb, st, jac=True))
    for key in red:
        assert red_m[key] == pytest.approx(red[key], rel=1e-6), key


def test_each_sensors_noise_is_estimated_from_its_residuals():
    """Injected 0.2 px / 25 mm, configured 0.5 px / 10 mm: the estimates come within 10 % of the
    injected noise, and the reported sigmas scale with them (the configured ones would not)."""
    opts = Options(noisy_initial_guess=(0.05, 0.05), seed=4)
    pb, _ = _problem(16, 4, opts, image_noise=0.2, range_noise=0.025)
    out = calibrate(pb, initial_state(pb))
    assert out.verdict == "converged" and not out.rejected
    for s in out.problem.sensors:
        true = 0.2 if s.is_camera else 0.025
        assert s.sigma == pytest.approx(true, rel=0.1), (s.name, s.sigma)
        assert out.noise[s.name]["configured"] == (0.5 if s.is_camera else 0.01)
        assert out.noise[s.name]["estimated"] == pytest.approx(s.sigma, rel=0.06)
        assert out.noise[s.name]["robust"] == pytest.approx(true, rel=0.15)
    fixed, _ = _problem(16, 4, Options(noisy_initial_guess=(0.05, 0.05), seed=4, estimate_noise=False),
                        image_noise=0.2, range_noise=0.025)
    fx = calibrate(fixed, initial_state(fixed))
    assert all(s.sigma == (0.5 if s.is_camera else 0.01) for s in fx.problem.sensors)  # kept as configured

    def sig(o):
        p = o.problem
        return transform_sigmas(p, covariance(p, evaluate(p, o.result.state, jac=True))[0])
    a, b = sig(out), sig(fx)
    # with the configured sigmas the single variance factor inflates the cameras' sigma (LiDARs dominate it)
    assert a["hand_camera"][0] < 0.8 * b["hand_camera"][0]


def test_a_problem_without_some_detections_keeps_every_other_residual():
    pb, _ = _problem(6, 1)
    st = solve(pb, initial_state(pb)).state
    full = {b.sensor.name: b for b in evaluate(pb, st, moments=False)}
    drop = [("002", "hand_camera"), ("004", "lidar3d")]
    sub, kept = without(pb, drop)
    assert sub.collections == pb.collections and list(kept) == list(range(6))
    for b in evaluate(sub, sliced_state(st, kept, False), moments=False):
        keep = ~np.isin([pb.collections[c] for c in full[b.sensor.name].ci],
                        [c for c, s in drop if s == b.sensor.name])
        np.testing.assert_allclose(b.r, full[b.sensor.name].r[keep], atol=1e-12)
    # a collection that loses every detection goes, with its pattern pose
    gone, kept = without(pb, [("003", s.name) for s in pb.sensors])
    assert "003" not in gone.collections and gone.dropped["003"] == "rejected as an outlier"
    assert len(gone.collections) == 5 and gone.layout.n_local == 5 and 3 not in kept
    assert sliced_state(st, kept, False).B.shape == (5, 4, 4)
    assert len(pb.collections) == 6  # the original is untouched


def _det(c, s, x):
    return {"collection": c, "sensor": s, "normalised_rms": x}


def test_rejection_round_rules():
    counts = {"cam_a": 20, "cam_b": 20, "lidar": 20}
    bad = [_det("007", "cam_a", 150.0), _det("007", "cam_b", 140.0), _det("012", "lidar", 90.0),
           _det("013", "lidar", 20.0)]
    sure, cands = vd.pick(bad, counts, [])
    # 012 is alone in its collection: sure; 007 has two: the caller tries both; 013 < half the worst: not now
    assert [d["collection"] for d in sure] == ["012"]
    assert [(d["collection"], d["sensor"]) for d in cands] == [("007", "cam_a"), ("007", "cam_b")]
    # no sensor loses more than a quarter of its detections
    rejected = [_det(f"{i:03d}", "lidar", 10.0) for i in range(5)]
    sure, cands = vd.pick(bad, counts, rejected)
    assert not sure and len(cands) == 2
    assert vd.pick(bad, {"cam_a": 1, "cam_b": 1, "lidar": 1}, []) == ([], [])  # nor its last one


def test_status_names_collections_sensors_and_sigmas():
    bad = [_det("007", "world_camera", 155.2), _det("012", "lidar3d", 7.24), _det("012", "lidar2d", 6.1)]
    assert vd.status_of("converged_with_outliers", bad) == \
        "converged with outliers: 007 (world_camera 155σ), 012 (lidar3d 7.2σ, lidar2d 6.1σ)"
    assert vd.status_of("converged", []) == "converged"
    many = [_det(f"{i:03d}", "cam", 50.0 - i) for i in range(8)]
    assert vd.status_of("converged_with_outliers", many).endswith("004 (cam 46σ), … (3 more)")


def test_gross_rule_uses_the_robust_noise_so_one_bad_detection_cannot_hide():
    """One hand-camera detection 25 px off. Collection 003 has two detections sharing one pattern
    pose, so the data cannot say which of them is wrong (the pose follows one, the other looks
    bad); the verdict names the collection, and rejection drops one of its detections, after which
    the rest is consistent again."""
    ds, clouds, truth = make_synthetic(12, seed=7, sensors=("world_camera", "hand_camera"))
    for p in ds["collections"]["003"]["labels"]["pattern_1"]["hand_camera"]["idxs"]:
        p["x"] += 25.0
    pb = build_problem(ds, None, Options(reject_outliers=False))
    out = calibrate(pb, initial_state(pb))
    assert out.verdict == "converged_with_outliers"
    assert out.status.startswith("converged with outliers: 003 (")
    assert {d["collection"] for d in out.gross} == {"003"}
    # judged on the robust noise (about the injected 0.5 px), not on the estimate the bad one inflates
    assert out.noise["hand_camera"]["robust"] < 0.6 < out.noise["hand_camera"]["estimated"]
    pb = build_problem(ds, None, Options())
    out = calibrate(pb, initial_state(pb))
    assert out.verdict == "converged" and not out.gross
    assert [d["collection"] for d in out.rejected] == ["003"]
    assert out.rejected[0]["reason"].startswith("normalised RMS")
    et, _ = transform_error(out.result.state.A["hand_camera"], truth["sensors"]["hand_camera"])
    assert et < 0.002 and out.noise["hand_camera"]["estimated"] < 0.6


def test_second_order_rows_give_the_exact_gradient():
    r = np.array([0.1, 1.5, 3.0, 40.0, -250.0])
    for loss in ("huber", "soft_l1"):
        w, r_eff = normal.robust_rows(r, loss, 2.0)
        assert np.all(w > 0)
        np.testing.assert_allclose(w * r_eff, normal.rho(r * r, loss, 2.0)[1] * r, rtol=1e-9)
        s = r * r
        _, d1, d2 = normal.rho(s, loss, 2.0, second=True)
        h = 1e-6 * np.maximum(s, 1.0)  # rho'' against a finite difference of rho'
        np.testing.assert_allclose(d2, (normal.rho(s + h, loss, 2.0)[1] - normal.rho(s - h, loss, 2.0)[1]) / (2 * h),
                                   rtol=1e-4, atol=1e-12)
