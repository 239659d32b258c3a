"""config validation refuses what no calibration can use, naming the key (with "did you mean"), and
config_tool answers every YAML file, however strange, with one JSON line."""
import io
import json
import os

import pytest

from atom_rviz_calibration.cli import config_tool
from atom_rviz_calibration.config import load_config, validate

from config_helpers import URDF_LINKS, message


def good():
    return {"description_file": "/nonexistent/robot.urdf", "world_link": "world", "version": 3,
            "max_duration_between_msgs": 0.5, "anchored_sensor": "cam",
            "sensors": {"cam": {"link": "hand_camera_rgb_optical_frame", "parent_link": "ee_link",
                                "child_link": "hand_camera_link", "topic_name": "/cam/image_raw", "modality": "rgb"}},
            "calibration_patterns": {"p": {"link": "pattern_link", "parent_link": "world", "fixed": True,
                                           "pattern_type": "charuco", "dictionary": "DICT_4X4_50",
                                           "border_size": 0.06, "dimension": {"x": 5, "y": 4},
                                           "size": 0.05, "inner_size": 0.03}}}


def problems_of(edit):
    raw = good()
    edit(raw)
    return validate(raw, links=URDF_LINKS)


def test_the_base_config_is_valid():
    assert problems_of(lambda r: None) == []


@pytest.mark.parametrize("topic", ["/x;touch y", "../../etc/passwd", "/cam//image", "/cam/", "cam image",
                                   "~image", "/" + "a" * 300, "/ca\u00e9m", "1cam"])
def test_topic_names_follow_the_ros_graph_name_rules(topic):
    got = problems_of(lambda r: r["sensors"]["cam"].update(topic_name=topic))
    assert [p.key for p in got] == ["sensors.cam.topic_name"], got
    assert "topic name" in got[0].message or "private name" in got[0].message


@pytest.mark.parametrize("topic", ["/cam/image_raw", "cam/image_raw", "/a_1/b2/c"])
def test_good_topic_names_pass(topic):
    assert problems_of(lambda r: r["sensors"]["cam"].update(topic_name=topic)) == []


def test_frame_names_cannot_start_with_a_slash_or_hold_spaces():
    got = problems_of(lambda r: r["sensors"]["cam"].update(parent_link="/ee_link"))
    assert "cannot start with '/'" in message(got, "sensors.cam.parent_link")
    got = problems_of(lambda r: r["calibration_patterns"]["p"].update(link="pattern link"))
    assert "whitespace" in message(got, "calibration_patterns.p.link")


def test_sensor_names_must_work_in_topic_names():
    got = problems_of(lambda r: r["sensors"].update({"hand-cam": r["sensors"].pop("cam")}))
    assert "letters, digits and '_'" in message(got, "sensors.hand-cam")


def test_pattern_parent_link_must_be_in_the_description():
    got = problems_of(lambda r: r["calibration_patterns"]["p"].update(parent_link="wrld"))
    assert "did you mean 'world'" in message(got, "calibration_patterns.p.parent_link")


@pytest.mark.parametrize("border, key", [(0, "x"), (0.04, "x"), ({"x": 0.06, "y": 0.049}, "y")])
def test_a_charuco_border_includes_the_outer_squares(border, key):
    got = problems_of(lambda r: r["calibration_patterns"]["p"].update(border_size=border))
    text = message(got, f"calibration_patterns.p.border_size.{key}")
    assert "smaller than the square (size 0.05 m)" in text and "outer row of squares" in text


@pytest.mark.parametrize("field, value, words", [
    ("size", 1e-320, "between 0.0001 and 100 m"), ("size", 1e3, "between 0.0001 and 100 m"),
    ("inner_size", 1e-320, "between 0.0001 and 100 m"), ("border_size", 1e-320, "0 or a length"),
    ("dimension", {"x": 1, "y": 4}, "at least 2 inner corners"), ("dimension", {"x": 10 ** 6, "y": 4}, "at most 1000"),
    ("dimension", {"x": 11, "y": 9}, "holds only 50"), ("size", 10 ** 400, "finite number"),
    ("size", True, "finite number")])
def test_pattern_lengths_and_counts_have_sensible_ranges(field, value, words):
    got = problems_of(lambda r: r["calibration_patterns"]["p"].update({field: value}))
    assert got and all(p.key.startswith("calibration_patterns.p.") for p in got), got
    assert any(words in p.message for p in got), got


def test_a_chessboard_needs_three_corners_per_axis():
    def edit(r):
        r["calibration_patterns"]["p"].update(pattern_type="chessboard", dimension={"x": 2, "y": 5})
    assert "at least 3 inner corners" in message(problems_of(edit), "calibration_patterns.p.dimension.x")


@pytest.mark.parametrize("rate, ok", [(1e-320, False), (0.05, False), (0.1, True), (30, True)])
def test_throttle_has_a_minimum_rate(rate, ok):
    got = problems_of(lambda r: r["sensors"]["cam"].update(throttle=rate))
    assert (got == []) == ok, got
    if not ok:
        assert "at least 0.1 Hz" in message(got, "sensors.cam.throttle")


def test_additional_tfs_need_both_frames():
    got = problems_of(lambda r: r.update(additional_tfs={"t": {"parent_link": "world"}}))
    assert "missing" in message(got, "additional_tfs.t.child_link")


# --------------------------------------------------------------------- YAML that is not a config
TAGGED = ["!!binary aGVsbG8=", "!!set {a, b}", "!!python/name:os.system", "2001-12-14t21:59:43.10-05:00",
          "2002-12-14", "!!float nan", "!!python/object/apply:os.system ['ls']", "!custom 1", "!!omap [a: 1]"]


@pytest.mark.parametrize("value", TAGGED)
def test_config_tool_prints_json_for_any_yaml_tag(tmp_path, capsys, value):
    path = tmp_path / "config.yml"
    path.write_text(f"world_link: {value}\ndescription_file: {value}\n")
    with pytest.raises(SystemExit) as exit_:
        config_tool.main(["validate", str(path)])
    out = capsys.readouterr().out
    reply = json.loads(out)
    assert exit_.value.code in (0, 2) and out.count("\n") == 1
    if reply["ok"]:
        keys = {p["key"] for p in reply["problems"]}
        assert "world_link" in keys and "description_file" in keys, reply
    else:
        assert reply["error"].startswith(str(path)) and "invalid YAML" in reply["error"], reply


@pytest.mark.parametrize("text, words", [
    ("a: " + "[" * 3000 + "]" * 3000, "nested more than 32 levels"),
    ("a: &a [x, x, x, x, x, x, x, x, x, x]\n" + "".join(f"{c}: &{c} [*{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}]\n"
                                                     for p, c in zip("abcdefgh", "bcdefghi")), "more than 100000"),
    ("a: 1\nb: \x00\n", "NUL"), ("a:\n" + " " * 400 + "b: 1\n", "indented more than")])
def test_deep_big_or_binary_yaml_is_one_problem(tmp_path, text, words):
    path = tmp_path / "config.yml"
    path.write_text(text)
    code, reply = config_tool.run(["validate", str(path)])
    assert code == 2 and not reply["ok"] and words in reply["error"], reply


def test_save_refuses_a_deep_request_without_touching_the_file(tmp_path):
    path = tmp_path / "config.yml"
    path.write_text("world_link: world\n")
    request = '{"changes": {"a": ' + "[" * 5000 + "]" * 5000 + "}}"
    code, reply = config_tool.run(["save", str(path)], io.StringIO(request))
    assert code == 2 and "nested" in reply["error"] and path.read_text() == "world_link: world\n"


def test_save_refuses_a_dotted_key_deeper_than_a_config(tmp_path):
    path = tmp_path / "config.yml"
    path.write_text("world_link: world\n")
    request = json.dumps({"changes": {".".join(["sensors"] * 200): 1}})
    code, reply = config_tool.run(["save", str(path)], io.StringIO(request))
    assert code == 1 and "not a dotted key" in reply["error"] and path.read_text() == "world_link: world\n"


def test_a_node_loads_a_v2_file_with_its_parameters_checked(tmp_path):
    path = tmp_path / "config.yml"
    path.write_text(open(os.path.join(os.path.dirname(__file__), "data", "config_v3.yml")).read()
                    .replace('topic_name: "/lidar3d/points"', 'topic_name: "/lidar3d/points;rm"'))
    cfg = load_config(str(path))
    assert "sensors.lidar3d.topic_name" in {p.key for p in cfg.problems}
