"""Several patterns at once (-psf, a fixed board on the wall with the moving one), anchored patterns
(-ap) and several anchored sensors (-as), on the seeded synthetic robot (testing.synthetic)."""
import numpy as np
import pytest

from atom_rviz_calibration.errors import DatasetError, SelectionError
from atom_rviz_calibration.geometry import perturb, trans_quat_from_matrix, transform_error
from atom_rviz_calibration.optim import (Options, build_problem, calibrate, covariance, evaluate, initial_state,
                                         transform_sigmas)
from atom_rviz_calibration.optim.state import apply_step
from atom_rviz_calibration.testing import make_synthetic


def _run(ds, clouds, **kw):
    pb = build_problem(ds, lambda c, s: clouds[(c, s)], Options(**kw))
    out = calibrate(pb, initial_state(pb))
    cov = covariance(out.problem, evaluate(out.problem, out.result.state, jac=True))[0]
    return out, transform_sigmas(out.problem, cov), cov


def test_fixed_and_moving_patterns_together():
    """The wall board (fixed) and the moving board in one problem: two views per collection, the
    wall's one pose estimated, every sensor recovered; the wall makes the static sensors' sigma smaller."""
    ds, clouds, truth = make_synthetic(16, seed=1, wall=True)
    out, sig, cov = _run(ds, clouds, use_incomplete_collections=True, noisy_initial_guess=(0.05, 0.05), seed=1)
    pb, st = out.problem, out.result.state
    assert out.verdict == "converged", out.message
    assert [p.name for p in pb.patterns] == ["pattern_1", "wall"] and len(pb.views) > 1.8 * len(pb.collections)
    assert list(pb.layout.patterns) == ["wall"] and pb.layout.n_local == len(pb.views)
    wall_views = pb.pattern_views("wall")
    assert np.allclose(st.B[wall_views], st.B[wall_views[0]])     # one pose for every view of a fixed pattern
    et, er = transform_error(st.B[wall_views[0]], truth["wall"])
    assert et < 0.005 and np.rad2deg(er) < 0.2, (et, np.rad2deg(er))
    for s in pb.sensors:
        et, er = transform_error(st.A[s.name], truth["sensors"][s.name])
        assert et < (0.002 if s.is_camera else 0.005), (s.name, et)
    _, sig1, _ = _run(ds, clouds, patterns=["pattern_1"], noisy_initial_guess=(0.05, 0.05), seed=1)
    assert sig["lidar3d"][0] < 0.9 * sig1["lidar3d"][0]


def test_pattern_selection_and_its_errors():
    ds, clouds, _ = make_synthetic(6, seed=2, wall=True)
    load = lambda c, s: clouds[(c, s)]  # noqa: E731
    only = build_problem(ds, load, Options(patterns=["wall"], sensors=["world_camera", "lidar3d"]))
    assert [p.name for p in only.patterns] == ["wall"] and only.pattern_fixed
    assert [p.name for p in build_problem(ds, load, Options(pattern="pattern_1")).patterns] == ["pattern_1"]
    with pytest.raises(SelectionError, match="-pattern and -psf both select patterns"):
        build_problem(ds, load, Options(pattern="wall", patterns=["wall"]))
    with pytest.raises(DatasetError, match="no pattern 'door'"):
        build_problem(ds, load, Options(patterns=["door"]))
    with pytest.raises(DatasetError, match=r"000: incomplete: not detected by lidar2d \(wall\).*try -uic"):
        build_problem(ds, load, Options())  # every pattern by default: the 2D LiDAR never sees the wall


def test_mixed_fixed_and_per_view_patterns_jacobian_matches_finite_differences():
    ds, clouds, _ = make_synthetic(3, seed=4, wall=True)
    pb = build_problem(ds, lambda c, s: clouds[(c, s)], Options(use_incomplete_collections=True,
                                                                 noisy_initial_guess=(0.03, 0.03), seed=5))
    st = initial_state(pb)
    G, V = pb.layout.n_global, pb.layout.n_local
    for k, b in enumerate(evaluate(pb, st, jac=True, moments=False)):
        full = np.zeros((len(b.r), G))
        full[:, b.gcols] = b.Jg
        for i in pb.layout.patterns["wall"]:
            d = np.zeros(G)
            d[i] = 1e-6
            fd = (evaluate(pb, apply_step(pb, st, d, None), moments=False)[k].r
                  - evaluate(pb, apply_step(pb, st, -d, None), moments=False)[k].r) / 2e-6
            assert np.allclose(fd, full[:, i], atol=1e-5 * max(np.abs(fd).max(), 1e-3) + 1e-6), (b.sensor.name, i)
        for j in range(6):
            dl = np.zeros((V, 6))
            dl[:, j] = 1e-6
            fd = (evaluate(pb, apply_step(pb, st, np.zeros(G), dl), moments=False)[k].r
                  - evaluate(pb, apply_step(pb, st, np.zeros(G), -dl), moments=False)[k].r) / 2e-6
            assert np.allclose(fd, b.Jl[:, j], atol=1e-5 * max(np.abs(fd).max(), 1e-3) + 1e-6), (b.sensor.name, j)
        wall_rows = np.isin(b.ci, pb.pattern_views("wall"))
        assert not b.Jl[wall_rows].any()  # a fixed pattern's views have no per-view pose


def _record_patterns(ds, truth, error=None):
    rng = np.random.default_rng(0)
    for i, col in enumerate(ds["collections"][c] for c in sorted(ds["collections"])):
        T = truth["pattern"][i] if error is None else perturb(truth["pattern"][i], error[0], error[1], rng)
        t, q = trans_quat_from_matrix(T)
        col["transforms"]["world-pattern_1"] = {"trans": t.tolist(), "quat": q.tolist(), "parent": "world",
                                                "child": "pattern_1"}


def test_anchored_patterns_are_held_at_their_recorded_pose():
    ds, clouds, truth = make_synthetic(10, seed=5)
    load = lambda c, s: clouds[(c, s)]  # noqa: E731
    with pytest.raises(DatasetError, match=r"-ap: the pose of pattern 'pattern_1' \('world-pattern_1'\) is not "
                                           "recorded in collection 000"):
        build_problem(ds, load, Options(anchor_patterns=True))
    _record_patterns(ds, truth)
    out, _, _ = _run(ds, clouds, anchor_patterns=True, noisy_initial_guess=(0.05, 0.05), seed=3)
    pb, st = out.problem, out.result.state
    assert pb.layout.n_local == 0 and pb.layout.patterns == {} and pb.patterns[0].anchored
    assert np.allclose(st.B, np.array(truth["pattern"])[[int(c) for c in pb.collections]])
    for s in pb.sensors:
        et, _ = transform_error(st.A[s.name], truth["sensors"][s.name])
        assert et < (0.002 if s.is_camera else 0.005 if s.name == "lidar3d" else 0.02), (s.name, et)  # lidar2d: weak


def test_anchor_sensors_holds_their_atomic_transforms():
    ds, clouds, _ = make_synthetic(10, seed=6)
    out, sig, _ = _run(ds, clouds, anchored_sensors=["lidar3d"], noisy_initial_guess=(0.05, 0.05), seed=4)
    pb, st = out.problem, out.result.state
    assert sorted(pb.anchored) == ["lidar3d", "world_camera"] and "lidar3d" not in pb.layout.atomic
    assert np.allclose(st.A["lidar3d"], pb.sensor("lidar3d").A0) and "lidar3d" not in sig
    with pytest.raises(SelectionError, match="-as: 'lidar2d' is not among the selected sensors"):
        build_problem(ds, lambda c, s: clouds[(c, s)], Options(sensors=["world_camera", "hand_camera"],
                                                              anchored_sensors=["lidar2d"]))


def test_a_flipped_detection_of_the_wall_is_rejected_and_named_with_its_pattern():
    ds, clouds, _ = make_synthetic(12, seed=7, wall=True)
    lab = ds["collections"]["004"]["labels"]["wall"]["world_camera"]
    n = len(lab["idxs"])
    lab["idxs"] = [dict(p, id=lab["idxs"][n - 1 - k]["id"]) for k, p in enumerate(lab["idxs"])]  # corner ids reversed
    out, _, _ = _run(ds, clouds, use_incomplete_collections=True)
    assert out.verdict == "converged", out.status
    assert [(d["collection"], d.get("pattern"), d["sensor"]) for d in out.rejected] == [("004", "wall", "world_camera")]
    assert "004 wall world_camera" in out.message
