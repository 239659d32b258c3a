"""One 180-degree-flipped camera detection: the verdict, rejection and robust losses, on a
30-collection demo dataset with perfect labels and on OpenCV's sample stereo photographs."""
import json
import os

import numpy as np
import pytest

from atom_rviz_calibration.cli import calibrate as calibrate_cli
from atom_rviz_calibration.dataset import load_dataset, save_dataset
from atom_rviz_calibration.demo import robot
from atom_rviz_calibration.demo.config import demo_pattern
from atom_rviz_calibration.demo.maker import make_dataset
from atom_rviz_calibration.optim import ACCURACY_BARS, Options, build_problem, calibrate, initial_state, solve
from atom_rviz_calibration.testing import stereo

FLIPPED = ("007", "world_camera")


@pytest.fixture(scope="module")
def flipped(tmp_path_factory):
    """A 30-collection perfect-label demo dataset whose world_camera detection of 007 is rotated by
    180 degrees (corner id k -> n - 1 - k, what an ambiguous chessboard gives)."""
    folder = tmp_path_factory.mktemp("flipped")
    paths = make_dataset(str(folder), 30, seed=0, labels="perfect")
    d = load_dataset(paths["dataset"])
    n = demo_pattern().n_corners
    lab = d["collections"][FLIPPED[0]]["labels"]["pattern_1"][FLIPPED[1]]
    for p in lab["idxs"]:
        p["id"] = n - 1 - p["id"]
    lab["idxs"].sort(key=lambda p: p["id"])
    save_dataset(d, str(folder / "flipped.json"))
    return {"json": str(folder / "flipped.json"), "gt": paths["ground_truth"], "dir": folder}


def _run(flipped, *flags):
    args = calibrate_cli.parse_args(["-json", flipped["json"], "-gt", flipped["gt"], *flags])
    return calibrate_cli.run(args)


def _within_bars(res):
    for name, s in res["sensors"].items():
        bt, br = ACCURACY_BARS[s["modality"]]
        assert s["error_translation_mm"] < bt and s["error_rotation_deg"] < br, (name, s["error_translation_mm"],
                                                                               s["error_rotation_deg"])


def test_the_flipped_detection_is_rejected_and_every_sensor_meets_its_bar(flipped):
    code, res = _run(flipped)
    assert code == 0 and res["status"] == "converged" and res["verdict"] == "converged"
    assert len(res["rejected"]) == 1
    rej = res["rejected"][0]
    # 007's two cameras disagree by the flip and share its pattern pose: the data names the collection;
    # whichever camera is dropped, the rest is consistent (the LiDARs cannot see the in-plane flip)
    assert rej["collection"] == "007" and rej["sensor"] in ("world_camera", "hand_camera")
    assert rej["normalised_rms"] > 50 and rej["round"] == 1 and "robust noise" in rej["reason"]
    assert "rejected 1 outlier detection: 007 " in res["message"]
    assert res["sensors"][rej["sensor"]]["n_rejected"] == 1
    assert not [o for o in res["outliers"] if o["gross"]]
    _within_bars(res)


def test_with_rejection_off_the_result_is_converged_with_outliers_and_exits_3(flipped, capsys, tmp_path):
    rf = tmp_path / "results.json"
    code = calibrate_cli.main(["-json", flipped["json"], "-gt", flipped["gt"], "-nor", "-rf", str(rf)])
    out = capsys.readouterr()
    res = json.loads(rf.read_text())
    assert code == 3 and res["exit_code"] == 3 and res["verdict"] == "converged_with_outliers"
    assert res["status"].startswith("converged with outliers: 007 (")
    assert "world_camera" in res["status"] and res["rejected"] == [] and not res["rejection"]["enabled"]
    assert [o for o in res["outliers"] if o["gross"]][0]["collection"] == "007"
    assert "converged with outliers: 007 (" in out.err and "rejection is off (-nor)" in out.err
    assert "gross: collection 007 sensor " in out.out
    # and the estimate is as bad as the status says
    assert max(s["error_translation_mm"] for s in res["sensors"].values()) > 10


@pytest.mark.parametrize("loss", ["huber", "soft_l1"])
def test_robust_losses_converge_and_the_outlier_is_still_dropped(flipped, loss):
    code, res = _run(flipped, "-loss", loss)
    assert code == 0 and res["verdict"] == "converged", res["message"]
    assert [d["collection"] for d in res["rejected"]] == ["007"]
    assert res["iterations"] < 100
    _within_bars(res)


@pytest.fixture(scope="module")
def photographs():
    return stereo.detections()


def test_robust_losses_converge_on_the_stereo_photographs_with_one_flipped_view(photographs):
    """Real photographs, right12 labelled rotated: with the plain IRLS weights huber / soft_l1 crept
    for hundreds of iterations; with the second-order rows they converge, to the baseline of the
    clean views."""
    assert len(photographs) == 13
    ds, keys = stereo.stereo_dataset(views=photographs)
    pb = build_problem(ds, None, Options(estimate_noise=False, reject_outliers=False))
    clean = solve(pb, initial_state(pb)).state.A["right_camera"][:3, 3]
    ds, _ = stereo.stereo_dataset(flip=("12",), views=photographs)
    for loss in ("huber", "soft_l1"):
        pb = build_problem(ds, None, Options(loss=loss, estimate_noise=False, reject_outliers=False))
        res = solve(pb, initial_state(pb))
        assert res.status == "converged" and res.iterations < 60, (loss, res.message)
        t = res.state.A["right_camera"][:3, 3]
        assert abs(np.linalg.norm(t) - np.linalg.norm(clean)) < 0.001, (loss, t, clean)  # 1 mm of an 84 mm baseline
    # the default (linear loss, rejection) drops one detection of that view and matches the clean baseline
    pb = build_problem(ds, None, Options())
    out = calibrate(pb, initial_state(pb))
    assert out.verdict == "converged" and [d["collection"] for d in out.rejected] == [f"{keys.index('12'):03d}"]
    t = out.result.state.A["right_camera"][:3, 3]
    assert abs(np.linalg.norm(t) - np.linalg.norm(clean)) < 0.001
    plain = build_problem(ds, None, Options(reject_outliers=False))
    bad = calibrate(plain, initial_state(plain))
    assert bad.verdict == "converged_with_outliers"
    assert np.linalg.norm(bad.result.state.A["right_camera"][:3, 3]) < 0.5 * np.linalg.norm(clean)


def test_stereo_rms_per_point_is_opencvs_reprojection_error(photographs):
    """calibrate's per-point RMS is OpenCV's convention: sqrt(mean(dx^2 + dy^2)) over the corners,
    computed here with cv2.projectPoints from the optimised poses; the per-coordinate one is 1/sqrt(2) of it."""
    import cv2
    from atom_rviz_calibration.geometry import invert
    from atom_rviz_calibration.optim import evaluate
    from atom_rviz_calibration.optim.report import results_dict
    ds, keys = stereo.stereo_dataset(views=photographs)
    pb = build_problem(ds, None, Options())
    out = calibrate(pb, initial_state(pb))
    st = out.result.state
    res = results_dict(out.problem, out.result, evaluate(out.problem, st, moments=False), {}, outcome=out)
    s = out.problem.sensor("right_camera")
    K = np.array(ds["sensors"]["right_camera"]["camera_info"]["K"]).reshape(3, 3)
    D = np.array(ds["sensors"]["right_camera"]["camera_info"]["D"])
    from atom_rviz_calibration.optim.residuals import pattern_world
    Tws, Twp = s.chain.evaluate(st, out.problem), pattern_world(out.problem, st)
    err = []
    for c in range(len(out.problem.collections)):
        T = invert(Tws[c]) @ Twp[c]  # pattern -> camera (one pattern: view c is collection c)
        rows = s.ci == c
        uv, _ = cv2.projectPoints(s.X[rows], cv2.Rodrigues(T[:3, :3])[0], T[:3, 3], K, D)
        err.append(uv.reshape(-1, 2) - s.uv[rows])
    err = np.vstack(err)
    want = float(np.sqrt(np.mean(np.sum(err ** 2, axis=1))))
    got = res["sensors"]["right_camera"]
    assert got["rms_per_point"] == pytest.approx(want, rel=1e-6)
    assert got["rms_per_coordinate"] == got["rms"] == pytest.approx(want / np.sqrt(2), rel=1e-6)
    assert 0.05 < want < 1.0  # sub-pixel, as OpenCV's own calibration of these images


def test_results_file_keys_for_the_panel(flipped, tmp_path):
    rf = tmp_path / "r.json"
    code = calibrate_cli.main(["-json", flipped["json"], "-rf", str(rf), "-csf", "10-19"])  # without 007
    res = json.loads(rf.read_text())
    assert code == 0 == res["exit_code"] and res["noise_estimation"] == "estimated"
    assert res["rejection"] == {"enabled": True, "threshold_sigma": 10.0, "rounds": 0} and res["rejected"] == []
    for name, s in res["sensors"].items():
        for key in ("rms", "rms_per_coordinate", "rms_per_point", "noise_sigma", "noise_sigma_configured",
                    "noise_sigma_estimated", "noise_sigma_robust", "redundancy", "n_detections", "n_rejected",
                    "sigma_translation_mm", "sigma_rotation_deg"):
            assert s[key] is not None, (name, key)
        assert s["noise_sigma_configured"] == (0.5 if s["modality"] == "rgb" else 0.01)
        injected = robot.DEPTH_NOISE_AT_1M if s["modality"] == "depth" else s["noise_sigma_configured"]
        assert s["noise_sigma"] == pytest.approx(injected, rel=0.1)  # 0.5 px / 1 cm / the depth camera's 2 mm at 1 m
        if s["modality"] == "rgb":
            assert s["rms_per_point"] == pytest.approx(np.sqrt(2) * s["rms"], rel=1e-9)
        else:
            assert s["rms_per_point"] == pytest.approx(s["rms"], rel=1e-9) and s["noise_sigma_limit"] > 0
    assert os.path.isfile(rf)
