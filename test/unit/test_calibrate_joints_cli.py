"""calibrate's flags for joints, additional transforms, patterns and anchors (-jsf -jpsf -atsf -psf
-ap -as -dnm): parsing, safe selections naming the flag, the results keys and the outputs, on
the demo robot's held-board scenario written by make_demo_dataset and on testing.arm in memory."""
import json

import numpy as np
import pytest

from atom_rviz_calibration.cli import calibrate as calibrate_cli
from atom_rviz_calibration.cli.flags import describe_flags
from atom_rviz_calibration.demo.maker import make_dataset
from atom_rviz_calibration.geometry import Robot, transform_error
from atom_rviz_calibration.testing.arm import make_arm_dataset


@pytest.fixture(scope="module")
def held(tmp_path_factory):
    out = tmp_path_factory.mktemp("held")
    return make_dataset(str(out), 16, seed=2, labels="perfect", scenario="held")


@pytest.fixture
def arm(tmp_path, monkeypatch):
    """testing.arm's dataset (position biases, an origin error), description beside it; calibrate's
    loader routed to it."""
    ds, clouds, truth, nominal = make_arm_dataset(20, 1)
    from atom_rviz_calibration.demo import robot
    (tmp_path / "robot.urdf").write_text(robot.urdf_text())
    ds["calibration_config"]["description_file"] = str(tmp_path / "robot.urdf")
    monkeypatch.setattr(calibrate_cli, "_load",
                        lambda path: (ds, str(tmp_path), lambda c, s: clouds[(c, s)]))
    return {"dir": tmp_path, "truth": truth, "dataset": ds}


def _run(path, *flags):
    return calibrate_cli.run(calibrate_cli.parse_args(["-json", path, *flags]))


def test_the_new_flags_are_described_once_for_the_panel():
    flags = {f["name"]: f for f in describe_flags()["flags"]}
    for name in ("-psf", "-jsf", "-jpsf", "-atsf"):
        assert flags[name]["group"] == "selection" and flags[name]["type"] == "string", name
        assert flags[name]["default"] == "all", name
        assert "parsed safely" in flags[name]["help"]
    assert flags["-as"]["type"] == "string" and flags["-as"]["long"] == "--anchor_sensors" and flags["-as"]["default"] is None
    assert flags["-ap"]["type"] == "bool" and flags["-ap"]["long"] == "--anchor_patterns"
    assert flags["-dnm"]["values"][0]["choices"] == ["quadratic", "constant"] and flags["-dnm"]["default"] == "quadratic"
    a = calibrate_cli.parse_args(["-json", "d.json", "-jsf", "elbow_joint", "-jpsf", "lambda name: name == 'position_bias'",
                                  "-atsf", "none", "-psf", "pattern_1", "-ap", "-as", "hand_camera", "-dnm", "constant"])
    assert (a.joint_selection_function, a.additional_tf_selection_function, a.anchor_patterns,
            a.anchor_sensors, a.depth_noise_model) == ("elbow_joint", "none", True, "hand_camera", "constant")


@pytest.mark.parametrize("flag,value,message", [
    ("-jsf", "elbow_jiont", "-jsf: joint selection 'elbow_jiont': unknown joint 'elbow_jiont'; joints: shoulder_lift_joint"),
    ("-jpsf", "lambda name: name == 'bias'", "-jpsf: joint parameter selection"),
    ("-atsf", "pattern_mount", "-atsf: additional transform selection 'pattern_mount': unknown additional transform"),
    ("-psf", "lambda name: name in ['wall']", "-psf: pattern selection"),
    ("-as", "hand_cam", "-as: sensor selection 'hand_cam': unknown sensor 'hand_cam'; sensors: hand_camera"),
    ("-jsf", "__import__('os').system('true')", "joint selection"),
])
def test_bad_selections_name_the_flag_and_exit_2(arm, flag, value, message):
    code, res = _run(str(arm["dir"] / "dataset.json"), flag, value)
    assert code == 2 and res["verdict"] == "failed"
    assert message in res["message"], res["message"]


def test_joint_results_errors_against_ground_truth_and_none(arm, tmp_path):
    gt = {"sensors": {}, "joints": {j: {"position_bias": v["position_bias"], "origin": {
        "xyz": [v["origin_x"], v["origin_y"], v["origin_z"]], "rpy": [v["origin_roll"], v["origin_pitch"], v["origin_yaw"]]}}
        for j, v in arm["truth"]["joints"].items()}}
    from atom_rviz_calibration.geometry import trans_quat_from_matrix
    gt["sensors"] = {s: dict(zip(("trans", "quat"), map(list, trans_quat_from_matrix(T))))
                     for s, T in arm["truth"]["sensors"].items()}
    (tmp_path / "gt.json").write_text(json.dumps(gt, default=float))
    code, res = _run(str(arm["dir"] / "dataset.json"), "-gt", str(tmp_path / "gt.json"), "-ox", str(tmp_path / "o.urdf"),
                     "-rf", str(tmp_path / "r.json"))
    assert code == 0, res["message"]
    eb = res["joints"]["elbow_joint"]["params"]["position_bias"]
    assert eb["units"] == "rad" and eb["true"] == pytest.approx(-0.008) and abs(eb["error"]) < 3 * eb["sigma"]
    assert res["joints"]["wrist_joint"]["params"]["origin_z"]["units"] == "m"
    assert res["anchored_sensors"] == [] and res["additional_tfs"] == {}
    assert res["patterns"]["pattern_1"] == dict(res["patterns"]["pattern_1"], fixed=False, anchored=False, transform=None)
    written = Robot.from_file(str(tmp_path / "o.urdf"))
    assert written.joints["wrist_joint"].origin[2, 3] == pytest.approx(res["joints"]["wrist_joint"]["origin"]["xyz"][2])
    json.dumps(res)
    code, res = _run(str(arm["dir"] / "dataset.json"), "-jsf", "none")
    assert code == 0 and res["joints"] == {}


def test_held_board_from_make_demo_dataset(held, tmp_path):
    """make_demo_dataset --scenario held: the mount calibrated with -ap, written to the URDF (edited
    in place: the dataset's description is the nominal.urdf beside it) and to -oj."""
    code, res = _run(held["dataset"], "-ssf", "!hand_camera", "-ap", "-gt", held["ground_truth"], "-nig", "0.05", "0.05",
                     "-ss", "3", "-ox", str(tmp_path / "cal.urdf"), "-oj", str(tmp_path / "cal" / "dataset.json"))
    assert code == 0, res["message"]
    mount = res["additional_tfs"]["pattern_mount"]
    assert mount["error_translation_mm"] < max(2 * mount["sigma_translation_mm"], 0.5), mount
    assert res["outputs"]["urdf_written_as"] == "edited"
    T = Robot.from_file(str(tmp_path / "cal.urdf")).joints["pattern_mount_joint"].origin
    true = Robot.from_file(held["true_urdf"]).joints["pattern_mount_joint"].origin
    assert transform_error(T, true)[0] < 0.002
    cal = json.load(open(tmp_path / "cal" / "dataset.json"))
    t = cal["collections"]["005"]["transforms"]["ee_link-pattern_mount_link"]["trans"]
    assert np.allclose(t, T[:3, 3], atol=1e-9)
    code, res = _run(held["dataset"], "-ssf", "!hand_camera")
    assert code == 1 and "additional transform pattern_mount cannot be separated from pattern pattern_1" in \
        res["message"].lower()
