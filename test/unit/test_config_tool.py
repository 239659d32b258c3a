"""config_tool: the panel's child process. stdout is exactly one JSON object; exit codes 0/1/2."""
import io
import json
import os
import shutil
import subprocess
import sys

import pytest

from atom_rviz_calibration.config import load_config
from atom_rviz_calibration.cli.config_tool import run

DATA = os.path.join(os.path.dirname(os.path.abspath(__file__)), "data")
SCRIPT = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))),
                      "scripts", "config_tool")


@pytest.fixture
def data(tmp_path, monkeypatch):
    folder = tmp_path / "data"
    shutil.copytree(DATA, folder)
    monkeypatch.setenv("ATOM_TEST_BAGS", "/bags")
    monkeypatch.setenv("ROS_BAGS", "/rosbags")
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(folder))
    return folder


def tool(*argv, stdin=None):
    """Run the real script as the panel does; return (exit code, parsed reply)."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in sys.path if p))
    proc = subprocess.run([sys.executable, SCRIPT, *argv], input=stdin, capture_output=True,
                          text=True, env=env, timeout=60)
    lines = proc.stdout.splitlines()
    assert len(lines) == 1, f"stdout must be one JSON line, got {proc.stdout!r} (stderr {proc.stderr})"
    return proc.returncode, json.loads(lines[0])


def test_script_is_executable_thin_wrapper():
    assert os.access(SCRIPT, os.X_OK)
    with open(SCRIPT) as f:
        text = f.read()
    assert text.startswith("#!/usr/bin/env python3\n") and "config_tool import main" in text


def test_load_v3(data):
    path = str(data / "config_v3.yml")
    code, reply = run(["load", path])
    assert code == 0 and reply["ok"] is True
    assert reply["path"] == path and reply["version"] == 3 and reply["problems"] == []
    assert reply["config"] == load_config(path).data
    json.dumps(reply, allow_nan=False)  # serialisable


def test_load_v2_via_script_resolves_packages(data):
    code, reply = tool("load", str(data / "mmtbot_calibration/calibration/config.yml"))
    assert code == 0 and reply["ok"] and reply["version"] == 2 and reply["problems"] == []
    assert reply["config"]["calibration_patterns"]["pattern_1"]["dictionary"] == "DICT_5X5_100"
    assert reply["config"]["max_duration_between_msgs"] == 1.0
    assert reply["config"]["description_path"].endswith("mmtbot_description/urdf/larcc.urdf.xacro")


def test_problems_are_not_fatal(data):
    path = data / "config_v3.yml"
    path.write_text(path.read_text().replace("size: 0.06", "size: .nan").replace(
        'modality: "rgb"', 'modality: "camera"'))
    for command in ("load", "validate"):
        code, reply = run([command, str(path)])
        assert code == 0 and reply["ok"]
        assert {p["key"] for p in reply["problems"]} == {"calibration_patterns.pattern_1.size",
                                                         "sensors.hand_camera.modality"}
    json.dumps(reply, allow_nan=False)  # .nan does not leak into the JSON
    assert reply["config"]["calibration_patterns"]["pattern_1"]["size"] == "nan"


def test_unparsable_file_exit_2(tmp_path):
    path = tmp_path / "config.yml"
    path.write_text("sensors: [a\n")
    code, reply = tool("load", str(path))
    assert code == 2 and reply["ok"] is False and "line 2" in reply["error"] and str(path) in reply["error"]
    code, reply = run(["validate", str(tmp_path / "missing.yml")])
    assert code == 2 and "cannot read" in reply["error"]


def test_save_applies_changes(data):
    path = data / "config_v3.yml"
    code, reply = tool("save", str(path), stdin=json.dumps(
        {"changes": {"calibration_patterns.pattern_1.size": 0.07, "anchored_sensor": "lidar3d"}}))
    assert code == 0 and reply == {**reply, "ok": True, "path": str(path)}
    cfg = load_config(str(path))
    assert cfg.data["calibration_patterns"]["pattern_1"]["size"] == 0.07
    assert cfg.data["anchored_sensor"] == "lidar3d"
    assert "# Seconds, in version 3." in path.read_text()


def test_save_invalid_writes_nothing(data):
    path = data / "config_v3.yml"
    before = path.read_bytes()
    code, reply = run(["save", str(path)], stdin=io.StringIO(json.dumps(
        {"changes": {"calibration_patterns.pattern_1.dimension": {"x": 0, "y": 8},
                     "anchored_sensor": "nobody"}})))
    assert code == 1 and reply["ok"] is False
    assert {p["key"] for p in reply["problems"]} == {"calibration_patterns.pattern_1.dimension.x",
                                                     "anchored_sensor"}
    assert path.read_bytes() == before


@pytest.mark.parametrize("stdin, match", [("not json", "stdin is not JSON"),
                                          ('{"changes": [1]}', "stdin must be"),
                                          ("[]", "stdin must be")])
def test_save_bad_request(data, stdin, match):
    code, reply = run(["save", str(data / "config_v3.yml")], stdin=io.StringIO(stdin))
    assert code == 2 and match in reply["error"]


def test_find(data):
    code, reply = run(["find", "mmtbot_calibration"])
    assert (code, reply) == (0, {"ok": True, "path": str(data / "mmtbot_calibration/calibration/config.yml")})
    code, reply = run(["find", "no_such_pkg"])
    assert (code, reply) == (2, {"ok": False, "error": "ROS package 'no_such_pkg' not found"})
    code, reply = run(["find", "mmtbot_description"])
    assert code == 2 and reply["error"].startswith("ROS package 'mmtbot_description' has no "
                                                   "calibration/config.yml")


@pytest.mark.parametrize("argv", [[], ["frobnicate", "x"], ["load"]])
def test_bad_arguments_answer_in_json(argv):
    code, reply = run(argv)
    assert code == 2 and reply["ok"] is False and "usage: config_tool" in reply["error"]


def test_bad_arguments_via_script():
    code, reply = tool("load")
    assert code == 2 and reply["ok"] is False


def test_schema_lists_what_the_config_accepts(data):
    code, reply = tool("schema")
    assert code == 0 and set(reply) == {"ok", "modalities", "pattern_types", "dictionaries"} and reply["ok"]
    assert reply["modalities"] == ["rgb", "depth", "lidar3d", "lidar2d"]
    assert reply["pattern_types"] == ["chessboard", "charuco"]
    assert reply["dictionaries"][0] == "DICT_4X4_50" and "DICT_APRILTAG_36h11" in reply["dictionaries"]
    path = data / "config_v3.yml"
    text = path.read_text()
    assert 'modality: "rgb"' in text and 'pattern_type: "charuco"' in text
    for key, values, old in (("modality", reply["modalities"], 'modality: "rgb"'),
                             ("pattern_type", reply["pattern_types"], 'pattern_type: "charuco"')):
        for value in values:  # every listed value is accepted, and a value outside the list is not
            path.write_text(text.replace(old, f'{key}: "{value}"', 1))
            assert not [p for p in run(["load", str(path)])[1]["problems"] if p["key"].endswith(key)], value
        path.write_text(text.replace(old, f'{key}: "bogus"', 1))
        assert [p for p in run(["load", str(path)])[1]["problems"] if p["key"].endswith(key)]
    assert run(["schema", "extra"])[0] == 2


def test_every_listed_dictionary_exists_in_opencv():
    cv2 = pytest.importorskip("cv2")
    from atom_rviz_calibration.config import ARUCO_DICTIONARIES
    from atom_rviz_calibration.collect.labelling import aruco_dictionary
    assert len(ARUCO_DICTIONARIES) == len(set(ARUCO_DICTIONARIES)) == 21
    for name in ARUCO_DICTIONARIES:
        assert isinstance(getattr(cv2.aruco, name), int), name
        assert aruco_dictionary(name) is not None
