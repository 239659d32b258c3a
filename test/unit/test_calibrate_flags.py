"""calibrate's flags: one definition feeds argparse and --describe-flags; bad values are refused
with one line naming the flag and what it accepts (exit 2, no traceback)."""
import json
import os
import subprocess
import sys

import pytest

from atom_rviz_calibration.cli import flags
from atom_rviz_calibration.optim import Options

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPT = os.path.join(ROOT, "scripts", "calibrate")
FLAG_KEYS = {"name", "long", "dest", "group", "help", "required", "type", "default", "values"}
VALUE_KEYS = {"metavar", "type", "unit", "min", "max", "min_exclusive", "max_exclusive", "choices",
              "suggested", "path_mode", "file_filter", "selects"}
VALUE_TYPES = {"int", "float", "choice", "path", "selection", "string"}


def script(*argv):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in sys.path if p))
    return subprocess.run([sys.executable, SCRIPT, *argv], capture_output=True, text=True, env=env, timeout=60)


def refused(capsys, argv):
    """parse_args(argv) must exit 2; returns its one stderr line."""
    with pytest.raises(SystemExit) as exc:
        flags.parse_args(argv)
    captured = capsys.readouterr()
    assert exc.value.code == 2 and captured.out == ""
    lines = captured.err.splitlines()
    assert len(lines) == 1 and "Traceback" not in captured.err, captured.err
    return lines[0]


def test_describe_flags_prints_one_json_object_with_every_key():
    proc = script("--describe-flags")
    assert proc.returncode == 0, proc.stderr
    assert len(proc.stdout.splitlines()) == 1
    doc = json.loads(proc.stdout)
    assert doc == json.loads(json.dumps(flags.describe_flags()))
    assert doc["program"] == "calibrate" and doc["format"] == 1
    groups = [g["id"] for g in doc["groups"]]
    assert len(groups) == len(set(groups)) and all(set(g) == {"id", "title"} for g in doc["groups"])
    names = [f["name"] for f in doc["flags"]] + [f["long"] for f in doc["flags"]]
    assert len(names) == len(set(names)) and len({f["dest"] for f in doc["flags"]}) == len(doc["flags"])
    for f in doc["flags"]:
        assert set(f) == FLAG_KEYS, f["name"]
        assert f["group"] in groups and f["help"] and f["dest"] == f["long"][2:]
        assert all(set(v) == VALUE_KEYS and v["type"] in VALUE_TYPES for v in f["values"]), f["name"]
        if not f["values"]:
            assert f["type"] == "bool" and f["default"] is False
        else:
            assert f["type"] == f["values"][0]["type"]
        for v in f["values"]:
            assert (v["choices"] is not None) == (v["type"] == "choice")
            assert (v["path_mode"] in ("open", "save")) == (v["type"] == "path")
            assert (v["selects"] in ("sensors", "collections")) == (v["type"] == "selection")
            if v["choices"] and f["default"] is not None:
                assert f["default"] in v["choices"]
            if v["type"] in ("int", "float") and v["suggested"] is not None:
                flags.flag_by_dest(f["dest"]).values[f["values"].index(v)].convert(str(v["suggested"]))
    assert [f["dest"] for f in doc["flags"] if f["required"]] == ["json_file"]
    by_dest = {f["dest"]: f for f in doc["flags"]}
    assert by_dest["noisy_initial_guess"]["default"] is None and len(by_dest["noisy_initial_guess"]["values"]) == 2
    assert by_dest["sample_residuals"]["type"] == "float"
    assert by_dest["results_file"]["values"][0]["path_mode"] == "save"
    assert not {"show_images", "initial_pose_ghost", "phased_execution", "all_joints_fixed"} & set(by_dest)
    assert by_dest["ros_visualization"]["type"] == "bool" and by_dest["ros_visualization"]["group"] == "output"


def test_parser_has_exactly_the_defined_flags():
    parser = flags.build_parser()
    options = {s for a in parser._actions for s in a.option_strings}
    defined = {s for f in flags.FLAGS for s in (f.name, f.long)}
    unsupported = {s for n, long, _ in flags.UNSUPPORTED for s in (n, long)}
    assert options == defined | unsupported | {"-h", "--help", "--describe-flags"}


def test_defaults_are_the_solver_defaults():
    from atom_rviz_calibration.cli.calibrate import options_from_args
    args = flags.parse_args(["-json", "d.json"])
    got, want = options_from_args(args, {"sensors": {}, "collections": {}}), Options()
    for name in ("sample_residuals", "loss", "f_scale", "max_iterations", "lidar_residual", "seed",
                 "optimize_intrinsics", "use_incomplete_collections", "remove_partial_detections",
                 "estimate_noise", "reject_outliers", "outlier_threshold"):
        assert getattr(got, name) == getattr(want, name), name
    assert got.sigma == want.sigma and tuple(got.noisy_initial_guess) == (0.0, 0.0)
    off = options_from_args(flags.parse_args(["-json", "d.json", "-nor", "-fns", "-ot", "7"]), {"sensors": {}, "collections": {}})
    assert (off.reject_outliers, off.estimate_noise, off.outlier_threshold) == (False, False, 7.0)


@pytest.mark.parametrize("argv,flag,accepts", [
    (["-sr", "nan"], "-sr (--sample_residuals)", "> 0"),
    (["-sr", "inf"], "-sr (--sample_residuals)", "> 0"),
    (["-sr", "0"], "-sr (--sample_residuals)", "> 0"),
    (["-sr", "-1"], "-sr (--sample_residuals)", "> 0"),
    (["-sr", "half"], "-sr (--sample_residuals)", "finite number"),
    (["-ss", "-1"], "-ss (--sample_seed)", ">= 0"),
    (["-ss", "1.5"], "-ss (--sample_seed)", "an integer"),
    (["-fs", "0"], "-fs (--f_scale)", "> 0"),
    (["-fs", "-1"], "-fs (--f_scale)", "> 0"),
    (["-fs", "nan"], "-fs (--f_scale)", "> 0"),
    (["-fs", "inf"], "-fs (--f_scale)", "> 0"),
    (["-ot", "0.5"], "-ot (--outlier_threshold)", ">= 1 (sigma)"),
    (["-ot", "nan"], "-ot (--outlier_threshold)", ">= 1 (sigma)"),
    (["-rgb_sigma", "inf"], "-rgb_sigma (--rgb_sigma)", "> 0 (px)"),
    (["-rgb_sigma", "0"], "-rgb_sigma (--rgb_sigma)", "> 0 (px)"),
    (["-lidar_sigma", "inf"], "-lidar_sigma (--lidar_sigma)", "> 0 (m)"),
    (["-mi", "0"], "-mi (--max_iterations)", ">= 1"),
    (["-mi", "-1"], "-mi (--max_iterations)", ">= 1"),
    (["-nig", "0.1", "nan"], "-nig (--noisy_initial_guess)", ">= 0 (rad)"),
    (["-nig", "-0.1", "0.1"], "-nig (--noisy_initial_guess)", ">= 0 (m)"),
    (["-loss", "cauchy"], "-loss (--loss)", "one of: linear, huber, soft_l1"),
    (["-lr", "point"], "-lr (--lidar_residual)", "one of: range, plane, plane_weighted"),
    (["-pattern", ""], "-pattern (--pattern)", "a string"),
])
def test_bad_values_are_refused_naming_the_flag_and_range(capsys, argv, flag, accepts):
    line = refused(capsys, ["-json", "d.json", *argv])
    assert line.startswith(f"calibrate: {flag}: expected ") and accepts in line, line


def test_results_file_that_is_a_directory_is_refused(capsys, tmp_path):
    line = refused(capsys, ["-json", "d.json", "-rf", str(tmp_path)])
    assert "-rf (--results_file)" in line and "is a directory" in line
    line = refused(capsys, ["-json", "d.json", "-ox", str(tmp_path)])
    assert "-ox (--output_xacro)" in line and "is a directory" in line


def test_output_json_over_the_input_dataset_is_refused(capsys, tmp_path, monkeypatch):
    (tmp_path / "sub").mkdir()
    (tmp_path / "dataset.json").write_text("{}")
    monkeypatch.chdir(tmp_path / "sub")
    line = refused(capsys, ["-json", str(tmp_path / "dataset.json"), "-oj", "../sub/../dataset.json"])
    assert "-oj (--output_json)" in line and "-json (--json_file)" in line and "elsewhere" in line
    os.symlink(tmp_path / "dataset.json", tmp_path / "link.json")
    line = refused(capsys, ["-json", str(tmp_path / "link.json"), "-oj", str(tmp_path / "dataset.json")])
    assert "-oj (--output_json)" in line
    args = flags.parse_args(["-json", str(tmp_path / "dataset.json"), "-oj", str(tmp_path / "out.json")])
    assert args.output_json.endswith("out.json")


@pytest.mark.parametrize("short,long", [(n, long) for n, long, _ in flags.UNSUPPORTED])
def test_flags_that_do_nothing_are_refused_with_the_reason(capsys, short, long):
    for typed in (short, long):
        line = refused(capsys, ["-json", "d.json", typed])
        assert line.startswith(f"calibrate: {short} ({long}) is not supported: ") and len(line) > 60, line


def test_the_real_command_refuses_in_one_line():
    proc = script("-json", "d.json", "-sr", "nan")
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.splitlines() == [proc.stderr.strip()] and "-sr (--sample_residuals)" in proc.stderr
    proc = script("-json", "d.json", "-si")
    assert proc.returncode == 2 and proc.stderr.startswith("calibrate: -si (--show_images) is not supported: ")
    proc = script("-sr", "0.5")  # -json missing
    assert proc.returncode == 2 and len(proc.stderr.splitlines()) == 1 and "-json" in proc.stderr


def test_good_values_are_converted():
    a = flags.parse_args(["-json", "d.json", "-sr", "3", "-ss", "0", "-fs", "1.5", "-mi", "1",
                          "-nig", "0", "0", "-ssf", "", "-loss", "soft_l1"])
    assert (a.sample_residuals, a.sample_seed, a.f_scale, a.max_iterations) == (3.0, 0, 1.5, 1)
    assert a.noisy_initial_guess == [0.0, 0.0] and a.sensor_selection_function == "" and a.loss == "soft_l1"


def test_ros_visualization_without_a_master_is_one_line_naming_the_flag(tmp_path):
    from atom_rviz_calibration.demo.maker import make_dataset
    paths = make_dataset(str(tmp_path / "d"), 3, seed=0, labels="perfect", side_files=False)
    env_master = os.environ.get("ROS_MASTER_URI")
    os.environ["ROS_MASTER_URI"] = "http://127.0.0.1:9"  # nothing listens there
    try:
        proc = script("-json", paths["dataset"], "-rv", "-rf", str(tmp_path / "r.json"))
    finally:
        if env_master is None:
            os.environ.pop("ROS_MASTER_URI")
        else:
            os.environ["ROS_MASTER_URI"] = env_master
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "-rv (--ros_visualization) needs" in lines[0], proc.stderr
    assert "master" in lines[0] or "rospy" in lines[0]
