"""config: loading v2/v3, normalisation, validation (every problem, named by key), paths."""
import copy
import os
import sys

import pytest

from atom_rviz_calibration.config import paths as config_paths
from atom_rviz_calibration.config import (find_package_config, infer_modality, load_config, normalise, resolve_path,
                                          validate)
from atom_rviz_calibration.errors import AtomError, ConfigError, Problem
from config_helpers import DATA, URDF_LINKS, V2, data, keys, message, resolver  # noqa: F401 (fixtures)


# ---------------------------------------------------------------------------------------- loading

def test_load_v3_normalised(data):
    cfg = load_config(str(data / "config_v3.yml"))
    assert cfg.problems == []
    d = cfg.data
    assert d["version"] == 3 and cfg.version == 3
    assert d["description_file"] == "robot.urdf"
    assert d["description_path"] == str(data / "robot.urdf")
    assert d["bag_file"] == "${ATOM_TEST_BAGS}/demo.bag" and d["bag_path"] == "/bags/demo.bag"
    assert d["world_link"] == "world" and d["anchored_sensor"] == "hand_camera"
    assert d["max_duration_between_msgs"] == pytest.approx(0.1)
    assert d["package_name"] == "mmtbot_calibration"
    assert {s: v["modality"] for s, v in d["sensors"].items()} == {
        "hand_camera": "rgb", "world_depth": "depth", "lidar3d": "lidar3d", "lidar2d": "lidar2d"}
    assert d["sensors"]["hand_camera"]["throttle"] == 5.0
    assert d["sensors"]["world_depth"]["throttle"] is None
    p1, p2 = d["calibration_patterns"]["pattern_1"], d["calibration_patterns"]["board_2"]
    assert p1 == {"link": "pattern_link", "parent_link": "world", "fixed": False,
                  "pattern_type": "charuco", "dictionary": "DICT_5X5_100",
                  "mesh_file": "package://atom_calibration/meshes/charuco_5X5_800x600.dae",
                  "border_size": {"x": 0.1, "y": 0.09}, "dimension": {"x": 11, "y": 8},
                  "size": 0.06, "inner_size": 0.045}
    assert p2["border_size"] == {"x": 0.02, "y": 0.02}  # scalar expanded
    assert p2["dictionary"] is None and p2["inner_size"] is None and p2["fixed"] is True
    assert isinstance(p1["dimension"]["x"], int)
    assert d["additional_tfs"] == {"base": {"parent_link": "world", "child_link": "base_link"}}
    assert d["joints"] == {"shoulder_pan_joint": {"params_to_calibrate": ["position_bias"]}}
    # plain Python only (JSON-able, no ruamel types)
    assert type(d["world_link"]) is str and type(d["sensors"]) is dict
    assert cfg.check() is cfg


def test_load_atom_v2_config(data, resolver):
    cfg = load_config(str(data / V2), package_resolver=resolver)
    assert cfg.problems == []  # links checked against the expanded xacro
    d = cfg.data
    assert d["version"] == 2 and cfg.singular_pattern
    assert list(d["calibration_patterns"]) == ["pattern_1"]
    assert d["calibration_patterns"]["pattern_1"]["dimension"] == {"x": 11, "y": 8}
    assert d["max_duration_between_msgs"] == pytest.approx(1.0)  # 1000 ms
    assert d["anchored_sensor"] is None  # "" in the file
    assert d["description_path"] == str(data / "mmtbot_description/urdf/larcc.urdf.xacro")
    assert d["bag_path"] == "/rosbags/mmtbot/11_03_2021.bag"
    assert {s: v["modality"] for s, v in d["sensors"].items()} == {
        "hand_camera": "rgb", "world_camera": "rgb", "3dlidar": "lidar3d"}
    assert d["additional_tfs"] == {} and d["joints"] == {} and d["package_name"] is None


def test_v2_xacro_link_check_finds_typo(data, resolver):
    path = data / V2
    path.write_text(path.read_text().replace('parent_link: "ee_link"', 'parent_link: "ee_lnk"'))
    cfg = load_config(str(path), package_resolver=resolver)
    assert "did you mean 'ee_link'" in message(cfg.problems, "sensors.hand_camera.parent_link")
    with pytest.raises(ConfigError, match=r"sensors\.hand_camera\.parent_link: link 'ee_lnk'"):
        cfg.check()


def test_xacro_module_missing_skips_link_check(data, resolver, monkeypatch):
    monkeypatch.setitem(sys.modules, "xacro", None)  # import xacro -> ImportError
    path = data / V2
    path.write_text(path.read_text().replace('parent_link: "ee_link"', 'parent_link: "ee_lnk"'))
    assert load_config(str(path), package_resolver=resolver).problems == []


def test_unset_env_var_in_bag_file(data, resolver, monkeypatch):
    monkeypatch.delenv("ROS_BAGS")
    cfg = load_config(str(data / V2), package_resolver=resolver)
    assert "$ROS_BAGS" in message(cfg.problems, "bag_file")
    assert cfg.data["bag_path"] is None


def test_unknown_package_in_description(data):
    cfg = load_config(str(data / V2), package_resolver=lambda p: None)
    assert "ROS package 'mmtbot_description' not found" in message(cfg.problems, "description_file")


@pytest.mark.parametrize("text, match", [
    ("world_link: world\nsensors: [a\n", r"config\.yml: invalid YAML at line 3"),
    ("world_link: world\n  bad: indent\n", r"config\.yml: invalid YAML at line 2"),
    ("a: 1\nb: 2\na: 3\n", r"config\.yml: invalid YAML at line 3"),  # duplicate key
    ("", r"config\.yml: the file is empty"),
    ("- 1\n- 2\n", r"config\.yml: expected a mapping at the top level"),
])
def test_broken_yaml_names_file_and_line(tmp_path, text, match):
    path = tmp_path / "config.yml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=match) as info:
        load_config(str(path))
    assert info.value.problems[0].key == str(path)
    assert isinstance(info.value, AtomError)


def test_missing_file(tmp_path):
    with pytest.raises(ConfigError, match=r"nothere\.yml: cannot read the config file"):
        load_config(str(tmp_path / "nothere.yml"))


def test_config_error_lists_every_problem():
    err = ConfigError([Problem("a.b", "first"), Problem("c", "second")])
    assert str(err) == "a.b: first\nc: second"
    assert err.problems[1].as_dict() == {"key": "c", "message": "second"}


# ------------------------------------------------------------------------------------- validation

def good_raw():
    return {
        "description_file": "/nonexistent/robot.urdf", "world_link": "world",
        "sensors": {"cam": {"link": "hand_camera_rgb_optical_frame", "parent_link": "ee_link",
                            "child_link": "hand_camera_link", "topic_name": "/cam/image_raw",
                            "modality": "rgb"}},
        "calibration_patterns": {"p": {"link": "pattern_link", "parent_link": "world", "fixed": True,
                                       "pattern_type": "charuco", "dictionary": "DICT_4X4_50",
                                       "border_size": 0.06, "dimension": {"x": 5, "y": 4},
                                       "size": 0.05, "inner_size": 0.03}},
        "anchored_sensor": "cam", "max_duration_between_msgs": 0.5, "version": 3}


def test_good_raw_is_valid():
    assert validate(good_raw(), links=URDF_LINKS) == []


def test_nonexistent_description_file_reported():
    assert "file not found" in message(validate(good_raw()), "description_file")


def _edit(path, value):
    raw = good_raw()
    *parents, last = path.split(".")
    node = raw
    for p in parents:
        node = node[p]
    if value is KeyError:
        del node[last]
    else:
        node[last] = value
    return raw


BAD = [  # (dotted path to edit, new value or KeyError to delete, problem key, message fragment)
    ("wrold_link", "x", "wrold_link", "unknown key (did you mean 'world_link'?)"),
    ("sensors.cam.frame", "x", "sensors.cam.frame", "unknown key"),
    ("calibration_patterns.p.colour", "x", "calibration_patterns.p.colour", "unknown key"),
    ("world_link", KeyError, "world_link", "missing required key"),
    ("description_file", KeyError, "description_file", "missing required key"),
    ("sensors.cam.topic_name", KeyError, "sensors.cam.topic_name", "missing required key"),
    ("calibration_patterns.p.size", KeyError, "calibration_patterns.p.size", "missing required key"),
    ("calibration_patterns.p.fixed", KeyError, "calibration_patterns.p.fixed", "missing required key"),
    ("calibration_patterns.p.border_size", KeyError, "calibration_patterns.p.border_size", "missing"),
    ("max_duration_between_msgs", KeyError, "max_duration_between_msgs", "missing required key"),
    ("sensors", ["cam"], "sensors", "expected a mapping"),
    ("sensors", {}, "sensors", "at least one sensor"),
    ("sensors.cam", "cam", "sensors.cam", "expected a mapping"),
    ("sensors.cam.link", 12, "sensors.cam.link", "expected a string"),
    ("sensors.cam.throttle", "fast", "sensors.cam.throttle", "expected a finite number"),
    ("sensors.cam.throttle", 0, "sensors.cam.throttle", "expected a number > 0"),
    ("calibration_patterns.p.fixed", "yes", "calibration_patterns.p.fixed", "expected true or false"),
    ("calibration_patterns.p.dimension", {"x": 0, "y": 4}, "calibration_patterns.p.dimension.x",
     "positive integer"),
    ("calibration_patterns.p.dimension", {"x": 5, "y": 4.5}, "calibration_patterns.p.dimension.y",
     "positive integer"),
    ("calibration_patterns.p.dimension", {"x": 5, "y": "4"}, "calibration_patterns.p.dimension.y",
     "positive integer"),
    ("calibration_patterns.p.dimension", {"x": 5}, "calibration_patterns.p.dimension.y",
     "positive integer"),
    ("calibration_patterns.p.dimension", 5, "calibration_patterns.p.dimension", "inner corners"),
    ("calibration_patterns.p.size", 0, "calibration_patterns.p.size", "expected a number > 0"),
    ("calibration_patterns.p.size", -0.1, "calibration_patterns.p.size", "expected a number > 0"),
    ("calibration_patterns.p.size", float("nan"), "calibration_patterns.p.size", "finite number"),
    ("calibration_patterns.p.size", True, "calibration_patterns.p.size", "finite number"),
    ("calibration_patterns.p.inner_size", 0.05, "calibration_patterns.p.inner_size", "smaller"),
    ("calibration_patterns.p.inner_size", KeyError, "calibration_patterns.p.inner_size", "missing"),
    ("calibration_patterns.p.dictionary", "DICT_5X5", "calibration_patterns.p.dictionary",
     "unknown ArUco dictionary 'DICT_5X5'"),
    ("calibration_patterns.p.dictionary", KeyError, "calibration_patterns.p.dictionary", "missing"),
    ("calibration_patterns.p.pattern_type", "circles", "calibration_patterns.p.pattern_type",
     "expected one of: chessboard, charuco"),
    ("calibration_patterns.p.border_size", {"x": -1, "y": 0}, "calibration_patterns.p.border_size.x",
     ">= 0"),
    ("calibration_patterns.p.border_size", "wide", "calibration_patterns.p.border_size",
     "expected a number or {x: .., y: ..}"),
    ("calibration_patterns", {}, "calibration_patterns", "at least one pattern"),
    ("sensors.cam.link", "cam_optical", "sensors.cam.link", "link 'cam_optical' is not in the robot"),
    ("sensors.cam.parent_link", "ee", "sensors.cam.parent_link", "is not in the robot description"),
    ("sensors.cam.child_link", "x", "sensors.cam.child_link", "is not in the robot description"),
    ("world_link", "map", "world_link", "link 'map' is not in the robot description"),
    ("anchored_sensor", "lidar", "anchored_sensor", "'lidar' is not a sensor; sensors: cam"),
    ("sensors.cam.modality", "camera", "sensors.cam.modality", "unknown modality 'camera'"),
    ("max_duration_between_msgs", -1, "max_duration_between_msgs", "expected a number >= 0"),
    ("max_duration_between_msgs", "1s", "max_duration_between_msgs", "finite number"),
    ("version", 4, "version", "expected 2 or 3"),
    ("joints", {"j": {"params_to_calibrate": ["origin_w"]}}, "joints.j.params_to_calibrate",
     "expected a list drawn from"),
    ("additional_tfs", {"t": {"parent_link": "world", "child": "x"}}, "additional_tfs.t.child",
     "unknown key"),
]


@pytest.mark.parametrize("path, value, key, fragment", BAD, ids=[f"{b[0]}={b[1]!r}" for b in BAD])
def test_each_bad_input_is_named(path, value, key, fragment):
    problems = validate(_edit(path, value), links=URDF_LINKS)
    assert fragment in message(problems, key)


def test_unknown_dictionary_lists_valid_names():
    msg = message(validate(_edit("calibration_patterns.p.dictionary", "DICT_5X5"), links=URDF_LINKS),
                  "calibration_patterns.p.dictionary")
    assert "DICT_5X5_100" in msg and "DICT_ARUCO_ORIGINAL" in msg and "DICT_4X4_50" in msg


def test_chessboard_needs_no_dictionary_or_inner_size():
    raw = good_raw()
    p = raw["calibration_patterns"]["p"]
    p.update(pattern_type="chessboard", dictionary="DICT_5X5")
    del p["inner_size"]
    assert validate(raw, links=URDF_LINKS) == []


def test_every_problem_reported_at_once():
    raw = good_raw()
    raw["wrold_link"] = 1
    raw["anchored_sensor"] = "nobody"
    raw["max_duration_between_msgs"] = -2
    raw["sensors"]["cam"].update(modality="sonar", link="nolink", throttle=-1)
    raw["calibration_patterns"]["p"].update(dimension={"x": -1, "y": 0}, size=0.02, inner_size=0.03,
                                            dictionary="DICT_5X5", pattern_type="charuco")
    problems = validate(raw, links=URDF_LINKS)
    assert keys(problems) == {
        "wrold_link", "anchored_sensor", "max_duration_between_msgs", "sensors.cam.modality",
        "sensors.cam.link", "sensors.cam.throttle", "calibration_patterns.p.dimension.x",
        "calibration_patterns.p.dimension.y", "calibration_patterns.p.inner_size",
        "calibration_patterns.p.dictionary"}
    with pytest.raises(ConfigError) as info:
        raise ConfigError(problems)
    assert len(str(info.value).splitlines()) == len(problems)


def test_validate_normalised_data(data):
    cfg = load_config(str(data / "config_v3.yml"))
    assert validate(cfg.data) == []
    bad = copy.deepcopy(cfg.data)
    bad["calibration_patterns"]["pattern_1"]["size"] = 0
    assert keys(validate(bad)) == {"calibration_patterns.pattern_1.size"}


def test_v2_normalised_data_not_converted_twice(data, resolver):
    cfg = load_config(str(data / V2), package_resolver=resolver)
    assert validate(cfg.data, package_resolver=resolver) == []


def test_v2_problem_keys_use_normalised_names(data, resolver):
    path = data / V2
    path.write_text(path.read_text().replace("size: 0.06", "size: -0.06"))
    cfg = load_config(str(path), package_resolver=resolver)
    assert keys(cfg.problems) == {"calibration_patterns.pattern_1.size"}


def test_both_pattern_forms_is_a_problem():
    raw = good_raw()
    raw["calibration_pattern"] = raw["calibration_patterns"]["p"]
    assert "keep only one" in message(validate(raw, links=URDF_LINKS), "calibration_pattern")


def test_broken_urdf_is_a_problem(tmp_path):
    (tmp_path / "robot.urdf").write_text("<robot><link name='a'></robot>")
    raw = _edit("description_file", "robot.urdf")
    msg = message(validate(raw, base_dir=str(tmp_path)), "description_file")
    assert "cannot read robot description" in msg


def test_links_read_from_urdf_file():
    raw = _edit("description_file", os.path.join(DATA, "robot.urdf"))
    assert validate(raw) == []
    raw["sensors"]["cam"]["link"] = "hand_camera_optical"
    assert "hand_camera_optical" in message(validate(raw), "sensors.cam.link")
    raw = _edit("description_file", os.path.join(DATA, "robot.urdf"))
    raw["joints"] = {"elbow_joint": {"params_to_calibrate": ["position_bias"]}}
    assert "joint 'elbow_joint'" in message(validate(raw), "joints.elbow_joint")


# -------------------------------------------------------------------------------------- modality

@pytest.mark.parametrize("topic, link, expected", [
    ("/hand_camera/rgb/image_raw", "optical", "rgb"),
    ("/world_camera/depth/image_raw", "optical", "depth"),
    ("/velodyne_points", "velodyne", "lidar3d"),
    ("/os1/cloud", "os1", "lidar3d"),
    ("/front/scan", "laser", "lidar2d"),
    ("/sensor/data", "camera_optical_frame", "rgb"),  # falls back to the link name
    ("/sensor/data", "thing", None),
])
def test_infer_modality_from_names(topic, link, expected):
    assert infer_modality({"topic_name": topic, "link": link})[0] == expected


@pytest.mark.parametrize("msg_type, expected", [
    ("sensor_msgs/Image", "rgb"), ("sensor_msgs/PointCloud2", "lidar3d"),
    ("sensor_msgs/LaserScan", "lidar2d"), ("sensor_msgs/CompressedImage", "rgb")])
def test_infer_modality_lookup_first(msg_type, expected):
    sensor = {"topic_name": "/laser/scan_points", "link": "x"}  # names alone would say lidar3d
    assert infer_modality(sensor, lambda topic: msg_type)[0] == expected


def test_depth_image_by_type_and_name():
    assert infer_modality({"topic_name": "/cam/depth/raw"}, lambda t: "sensor_msgs/Image")[0] == "depth"


def test_failed_lookup_falls_back_and_is_explained():
    def lookup(topic):
        raise RuntimeError("no master")
    raw = _edit("sensors.cam", {"link": "ee_link", "parent_link": "world", "child_link": "ee_link",
                                "topic_name": "/thing/data"})
    msg = message(validate(raw, links=URDF_LINKS, msg_type_lookup=lookup), "sensors.cam.modality")
    assert "cannot be inferred" in msg and "no master" in msg and "rgb, depth, lidar3d, lidar2d" in msg


def test_uninferable_modality_is_a_problem_not_a_crash():
    raw = _edit("sensors.cam.modality", KeyError)
    raw["sensors"]["cam"].update(topic_name="/thing/data", link="ee_link")
    data, problems = normalise(raw)
    assert data["sensors"]["cam"]["modality"] is None
    assert "cannot be inferred" in message(problems, "sensors.cam.modality")


# ------------------------------------------------------------------------------------------ paths

def test_resolve_path_forms(tmp_path, monkeypatch):
    monkeypatch.setenv("HOME", "/home/tester")
    monkeypatch.setenv("WS", "/ws")
    monkeypatch.delenv("NOPE_NOT_SET", raising=False)
    pkg = {"pkg": "/opt/pkg"}.get
    assert resolve_path("/a/b.urdf") == "/a/b.urdf"
    assert resolve_path("file:///a/b.urdf") == "/a/b.urdf"
    assert resolve_path("file://home/user/b.urdf") == "/home/user/b.urdf"  # ATOM's form
    assert resolve_path("~/b.urdf") == "/home/tester/b.urdf"
    assert resolve_path("$WS/b.urdf") == "/ws/b.urdf"
    assert resolve_path("${WS}/x/../b.urdf") == "/ws/b.urdf"
    assert resolve_path("$(WS)/b.urdf") == "/ws/b.urdf"
    assert resolve_path("package://pkg/urdf/r.xacro", package_resolver=pkg) == "/opt/pkg/urdf/r.xacro"
    assert resolve_path("$(find pkg)/urdf/r.xacro", package_resolver=pkg) == "/opt/pkg/urdf/r.xacro"
    assert resolve_path("urdf/r.urdf", base_dir="/cfg") == "/cfg/urdf/r.urdf"
    monkeypatch.chdir(tmp_path)
    assert resolve_path("r.urdf") == str(tmp_path / "r.urdf")
    with pytest.raises(ConfigError, match=r"bag_file: environment variable \$NOPE_NOT_SET is not set"):
        resolve_path("${NOPE_NOT_SET}/x.bag", key="bag_file")
    with pytest.raises(ConfigError, match=r"ROS package 'other' not found"):
        resolve_path("package://other/x", package_resolver=pkg)
    with pytest.raises(ConfigError, match="non-empty path"):
        resolve_path("  ")


def test_default_package_resolver_uses_ros_package_path(monkeypatch):
    monkeypatch.setenv("ROS_PACKAGE_PATH", DATA)
    expected = os.path.join(DATA, "mmtbot_description", "urdf", "larcc.urdf.xacro")
    assert resolve_path("package://mmtbot_description/urdf/larcc.urdf.xacro") == expected
    assert config_paths._scan_ros_package_path("mmtbot_description") == os.path.join(
        DATA, "mmtbot_description")
    assert config_paths._scan_ros_package_path("not_a_package") is None
    assert find_package_config("mmtbot_calibration") == os.path.join(DATA, V2)
    with pytest.raises(ConfigError, match="ROS package 'nope_pkg' not found"):
        find_package_config("nope_pkg")
    with pytest.raises(ConfigError, match="has no calibration/config.yml"):
        find_package_config("mmtbot_description")
