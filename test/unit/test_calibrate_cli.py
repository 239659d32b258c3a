"""calibrate command: flags, safe selections, outputs (-rf, -ox, -oj, -gt) and bad input.

The dataset comes from testing.synthetic (seeded ground truth); ``_load`` is replaced so the
test does not depend on the data layer's file formats."""
import json
import math
import re

import numpy as np
import pytest

from atom_rviz_calibration.cli import calibrate as calibrate_cli
from atom_rviz_calibration.testing import make_synthetic, urdf_text
from atom_rviz_calibration.geometry import trans_quat_from_matrix
from atom_rviz_calibration.geometry import Robot


@pytest.fixture
def synth(tmp_path, monkeypatch):
    """Write a synthetic dataset + nominal URDF; route calibrate's loader to it."""
    ds, clouds, truth = make_synthetic(12, seed=3)
    (tmp_path / "robot.urdf").write_text(urdf_text())
    ds["calibration_config"]["description_file"] = str(tmp_path / "robot.urdf")
    gt = {"sensors": {s: dict(zip(("trans", "quat"), map(list, trans_quat_from_matrix(T))))
                      for s, T in truth["sensors"].items()}}
    (tmp_path / "ground_truth.json").write_text(json.dumps(gt, default=float))
    state = {"dataset": ds, "clouds": clouds}

    def fake_load(path):
        if not path.endswith("dataset.json"):
            raise calibrate_cli.DatasetError(f"-json: dataset file '{path}' does not exist")

        def load_data(c, s):
            if (c, s) not in state["clouds"]:
                raise FileNotFoundError(f"{tmp_path}/{s}_{c}.pcd")
            return state["clouds"][(c, s)]
        return state["dataset"], str(tmp_path), load_data
    monkeypatch.setattr(calibrate_cli, "_load", fake_load)
    state["dir"] = tmp_path
    return state


def _run(synth, *flags):
    args = calibrate_cli.parse_args(["-json", str(synth["dir"] / "dataset.json"), *flags])
    return calibrate_cli.run(args)


def test_parse_the_atom_flags():
    a = calibrate_cli.parse_args(["-json", "d.json", "-v", "-vo", "-oi", "-sr", "0.5", "-ss", "7",
                                  "-uic", "-rpd", "-nig", "0.1", "0.17", "-ssf", "lambda name: True",
                                  "-csf", "0-5", "-ox", "o.urdf", "-oj", "o.json",
                                  "-loss", "huber", "-rf", "r.json", "-gt", "t.urdf"])
    assert a.json_file == "d.json" and a.optimize_intrinsics and a.sample_residuals == 0.5 and a.sample_seed == 7
    assert a.noisy_initial_guess == [0.1, 0.17] and a.loss == "huber" and a.use_incomplete_collections
    assert a.collection_selection_function == "0-5" and a.output_xacro == "o.urdf" and a.ground_truth == "t.urdf"
    with pytest.raises(SystemExit):
        calibrate_cli.parse_args(["-v"])  # -json is required
    with pytest.raises(SystemExit):
        calibrate_cli.parse_args(["-json", "d.json", "-loss", "cauchy"])


def test_run_with_selections_ground_truth_and_results(synth):
    code, res = _run(synth, "-csf", "lambda name: int(name) < 10", "-ssf", "lambda name: name != 'lidar2d'",
                     "-nig", "0.1", "0.1745", "-ss", "1", "-gt", str(synth["dir"] / "ground_truth.json"))
    assert code == 0, res["message"]
    assert res["status"] == "converged"
    assert sorted(res["collections"]) == [f"{i:03d}" for i in range(10)]
    assert set(res["sensors"]) == {"world_camera", "hand_camera", "lidar3d"}
    for name, s in res["sensors"].items():
        for key in ("modality", "units", "rms", "n_residuals", "sigma_translation_mm", "sigma_rotation_deg",
                    "error_translation_mm", "error_rotation_deg", "transform"):
            assert key in s
        assert set(s["transform"]) == {"parent", "child", "trans", "quat"}
    hc = res["sensors"]["hand_camera"]
    assert hc["units"] == "px" and 0.35 < hc["rms"] < 0.65 and hc["error_translation_mm"] < 3.0
    assert res["sensors"]["lidar3d"]["units"] == "m" and res["sensors"]["lidar3d"]["error_translation_mm"] < 10.0
    json.dumps(res)  # serialisable as is


def test_unsafe_selection_is_rejected_not_evaluated(synth, tmp_path):
    marker = tmp_path / "pwned"
    code, res = _run(synth, "-csf", f"lambda name: __import__('os').system('touch {marker}') == 0")
    assert code == 2 and res["status"] == "failed" and not marker.exists()
    assert "accepted" in res["message"] or "not" in res["message"]


@pytest.mark.parametrize("flags,pattern", [
    (("-csf", "lambda name: int(name) > 900"), "matches no collection"),
    (("-ssf", "lambda name: name == 'nope'"), "sensor"),
])
def test_empty_selection_is_a_clear_error(synth, flags, pattern):
    code, res = _run(synth, *flags)
    assert code == 2 and re.search(pattern, res["message"]), res["message"]


def test_sensor_without_detections(synth):
    for col in synth["dataset"]["collections"].values():
        col["labels"]["pattern_1"]["lidar2d"] = {"detected": False, "idxs": [], "idxs_limit_points": []}
    code, res = _run(synth, "-uic")
    assert code == 2 and "lidar2d" in res["message"] and "no detections" in res["message"]
    code, res = _run(synth)  # without -uic every collection is incomplete
    assert code == 2 and "no collection is left" in res["message"] and "lidar2d" in res["message"]


def test_dataset_without_the_anchored_sensor(synth):
    synth["dataset"]["calibration_config"]["anchored_sensor"] = "ghost_camera"
    code, res = _run(synth)
    assert code == 2 and "ghost_camera" in res["message"] and "anchored" in res["message"]
    synth["dataset"]["calibration_config"]["anchored_sensor"] = "world_camera"
    code, res = _run(synth, "-ssf", "lambda name: name != 'world_camera'")
    assert code == 2 and "anchored" in res["message"]


def test_nan_in_labels(synth):
    synth["dataset"]["collections"]["004"]["labels"]["pattern_1"]["hand_camera"]["idxs"][2]["x"] = math.nan
    code, res = _run(synth)
    assert code == 2 and "NaN" in res["message"] and "004" in res["message"] and "hand_camera" in res["message"]


def test_missing_side_file(synth):
    del synth["clouds"][("002", "lidar3d")]
    code, res = _run(synth)
    assert code == 2 and "lidar3d" in res["message"] and "002" in res["message"]
    assert "data file" in res["message"]


def test_output_xacro_changes_only_the_atomic_joint_origins(synth):
    out = synth["dir"] / "calibrated.urdf"
    code, res = _run(synth, "-ox", str(out), "-nig", "0.05", "0.05", "-ss", "2")
    assert code == 0 and res["outputs"]["urdf"] == str(out)
    before, after = (synth["dir"] / "robot.urdf").read_text(), out.read_text()
    strip = re.compile(r"<origin[^>]*/>")
    lines_b, lines_a = before.splitlines(), after.splitlines()
    assert len(lines_b) == len(lines_a)
    changed = {i for i, (b, a) in enumerate(zip(lines_b, lines_a)) if b != a}
    for i in changed:  # only origin elements differ...
        assert strip.sub("", lines_b[i]) == strip.sub("", lines_a[i])
    rb, ra = Robot(before), Robot(after)
    moved = {n for n in rb.joints if not np.allclose(rb.joints[n].origin, ra.joints[n].origin, atol=1e-9)}
    # ...and exactly the calibrated (non-anchored) sensors' joints moved
    assert moved == {"lidar3d_joint", "hand_camera_link_joint", "lidar2d_joint"}
    for name, s in res["sensors"].items():
        if s["anchored"]:
            continue
        j = ra.joint_between(s["transform"]["parent"], s["transform"]["child"])
        t, _ = trans_quat_from_matrix(j.origin)
        assert np.allclose(t, s["transform"]["trans"], atol=1e-8)


def test_output_json_has_the_optimised_transforms(synth, monkeypatch):
    written = {}
    monkeypatch.setattr(calibrate_cli, "write_dataset", lambda d, p, src=None: written.update(d=d, p=p))
    code, res = _run(synth, "-oj", str(synth["dir"] / "out.json"))
    assert code == 0 and written["p"].endswith("out.json")
    tf = written["d"]["collections"]["000"]["transforms"]["tripod_top-lidar3d"]
    assert np.allclose(tf["trans"], res["sensors"]["lidar3d"]["transform"]["trans"])
    assert "world-pattern_1" in written["d"]["collections"]["000"]["transforms"]


def test_main_prints_the_problem_and_exits_nonzero(tmp_path, capsys):
    rf = tmp_path / "res.json"
    code = calibrate_cli.main(["-json", str(tmp_path / "missing.json"), "-rf", str(rf)])
    err = capsys.readouterr().err
    assert code == 2 and "does not exist" in err and "Traceback" not in err
    assert json.loads(rf.read_text())["status"] == "failed"


def test_stop_request_keeps_the_best_iterate_and_writes_results(synth, tmp_path):
    args = calibrate_cli.parse_args(["-json", str(synth["dir"] / "dataset.json"), "-nig", "0.1", "0.17", "-ss", "3"])
    calls = {"n": 0}

    def stop():  # SIGINT arrives after the first accepted step
        calls["n"] += 1
        return calls["n"] > 1
    records = []
    code, res = calibrate_cli.run(args, progress=records.append, stop=stop)
    assert code == 130 and res["status"] == "stopped" and res["iterations"] == 1
    assert records[0]["status"] == "starting" and records[-1]["status"] == "stopped"
    assert records[-1]["total_error"] < records[0]["total_error"]
    assert set(res["sensors"]) == {"world_camera", "hand_camera", "lidar3d", "lidar2d"}


def test_optimize_intrinsics_recovers_a_wrong_focal_length(synth):
    cams = [s for s, d in synth["dataset"]["sensors"].items() if d["modality"] == "rgb"]
    true_fx = synth["dataset"]["sensors"]["hand_camera"]["camera_info"]["K"][0]
    info = dict(synth["dataset"]["sensors"]["hand_camera"]["camera_info"])
    info["K"] = list(info["K"])
    info["K"][0] *= 1.01  # 1 % off
    synth["dataset"]["sensors"]["hand_camera"]["camera_info"] = info
    code, res = _run(synth)
    rms_fixed = res["sensors"]["hand_camera"]["rms"]
    code, res = _run(synth, "-oi")
    assert code == 0 and cams
    assert abs(res["sensors"]["hand_camera"]["intrinsics"][0] - true_fx) < 0.003 * true_fx
    assert res["sensors"]["hand_camera"]["rms"] < 0.8 * rms_fixed


@pytest.mark.parametrize("mode", ["plane", "plane_weighted"])
def test_lidar_residual_modes(synth, mode):
    code, res = _run(synth, "-lr", mode)
    assert code == 0 and res["sensors"]["lidar3d"]["rms"] < 0.012


def test_sample_residuals_keeps_a_fraction_of_the_lidar_points(synth):
    _, full = _run(synth)
    code, half = _run(synth, "-sr", "0.5", "-ss", "1")
    assert code == 0
    n_full, n_half = full["sensors"]["lidar3d"]["n_residuals"], half["sensors"]["lidar3d"]["n_residuals"]
    assert 0.4 * n_full < n_half < 0.6 * n_full


def test_evaluate_cli_bad_input(tmp_path, capsys):
    from atom_rviz_calibration.cli import evaluate as evaluate_cli
    assert evaluate_cli.main(["-json", str(tmp_path / "nope.json")]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_remove_partial_detections(synth):
    partial = [c for c, col in synth["dataset"]["collections"].items()
               if len(col["labels"]["pattern_1"]["hand_camera"]["idxs"]) < 63]
    assert partial  # the synthetic hand camera sometimes sees only part of the board
    code, res = _run(synth, "-rpd")
    assert code == 0 and set(partial) & set(res["dropped_collections"]) == set(partial)
    assert not set(partial) & set(res["collections"])


def test_output_xacro_from_a_macro_writes_the_expanded_urdf(synth):
    pytest.importorskip("xacro")
    text = urdf_text()
    m = re.search(r'  <joint name="lidar3d_joint".*?</joint>\n', text, re.S)
    body = m.group(0).replace('name="lidar3d_joint"', 'name="${sensor}_joint"')  # not literal: needs expanding
    macro = ('  <xacro:macro name="lidar_mount" params="sensor">\n' + body + '  </xacro:macro>\n'
             '  <xacro:lidar_mount sensor="lidar3d"/>\n')
    xtext = text.replace('<robot name="synthetic">',
                         '<robot name="synthetic" xmlns:xacro="http://www.ros.org/wiki/xacro">')
    xtext = xtext.replace(m.group(0), macro)
    (synth["dir"] / "robot.urdf.xacro").write_text(xtext)
    synth["dataset"]["calibration_config"]["description_file"] = str(synth["dir"] / "robot.urdf.xacro")
    out = synth["dir"] / "calibrated.urdf"
    code, res = _run(synth, "-ox", str(out))
    assert code == 0, res["message"]
    ra = Robot(out.read_text())
    t, _ = trans_quat_from_matrix(ra.joint_between("tripod_top", "lidar3d").origin)
    assert np.allclose(t, res["sensors"]["lidar3d"]["transform"]["trans"], atol=1e-8)
    assert "xacro:macro" not in out.read_text()


def test_progress_names_the_two_phases_and_steps_at_the_switch(synth):
    """The LiDAR residual model changes between the solver's phases, and with it the cost: the
    records say which phase they belong to, and phase 2 starts at phase 1's last iteration."""
    args = calibrate_cli.parse_args(["-json", str(synth["dir"] / "dataset.json"), "-nig", "0.1", "0.17", "-ss", "3"])
    records = []
    code, res = calibrate_cli.run(args, progress=records.append)
    assert code == 0 and res["status"] == "converged"
    phase1 = [r for r in records if r["message"].startswith("phase 1/2")]
    phase2 = [r for r in records if r["message"].startswith("phase 2/2")]
    assert phase1 and phase2, [r["message"] for r in records]
    assert phase2[0]["iteration"] == phase1[-1]["iteration"]
    # the last record is the verdict, at the last iteration; no record before it says "converged"
    assert records[-1]["status"] == "converged" and records[-1]["iteration"] == max(r["iteration"] for r in records)
    assert records[-1]["iteration"] == res["iterations"] >= phase2[-1]["iteration"]
    assert records[-1]["message"] == res["message"]
    assert all(r["status"] in ("starting", "running") for r in records[:-1])
    its = [r["iteration"] for r in records]
    assert its == sorted(its)
