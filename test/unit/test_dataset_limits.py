"""Bad datasets, store requests and selections are refused in one message naming the key; a refused
delete rewrites nothing; calibrate answers a bad dataset with exit 2 and still writes its -rf file."""
import json
import os

import pytest

from atom_rviz_calibration.cli import calibrate
from atom_rviz_calibration.dataset import DatasetStore, load_dataset, select_collections, select_sensors
from atom_rviz_calibration.demo.maker import make_dataset
from atom_rviz_calibration.errors import DatasetError, SelectionError

from dataset_helpers import SENSORS, add, write_dataset


def refused(tmp_path, edit):
    dataset = json.loads(json.dumps(write_dataset(tmp_path)))  # never edit the helpers' shared SENSORS
    edit(dataset)
    (tmp_path / "dataset.json").write_text(json.dumps(dataset))
    with pytest.raises(DatasetError) as err:
        load_dataset(str(tmp_path))
    return str(err.value)


@pytest.mark.parametrize("edit, words", [
    (lambda d: d["sensors"]["cam"]["camera_info"]["D"].__setitem__(0, True),
     "sensors.cam.camera_info.D[0]: expected a finite number, got True (a boolean is not a number)"),
    (lambda d: d["sensors"]["cam"]["camera_info"].update(K=[1.0]), "sensors.cam.camera_info.K: expected a list of 9"),
    (lambda d: d["sensors"]["cam"]["camera_info"].update(D="0 0 0 0 0"), "sensors.cam.camera_info.D: expected a list"),
    (lambda d: d["sensors"]["cam"]["camera_info"]["K"].__setitem__(0, -600.0), "fx = K[0] and fy = K[4] must be > 0"),
    (lambda d: d["sensors"]["cam"].update(chain=True), "sensors.cam.chain: expected a list"),
    (lambda d: d["sensors"]["cam"].update(calibration_parent=None), "sensors.cam.calibration_parent"),
    (lambda d: d["collections"]["001"]["data"]["scan"].update(range_min=-1),
     "collection '001': data.scan.range_min: expected a finite number >= 0"),
    (lambda d: d["collections"]["001"]["data"]["scan"].update(ranges=["1.0"]), "data.scan.ranges[0]"),
    (lambda d: d["collections"]["000"]["data"]["cam"].update(data_file="cam\x00.png"), "expected a plain file name"),
    (lambda d: d["collections"]["000"]["labels"]["pattern_1"]["lidar"].update(idxs=[10 ** 20]), "point index"),
    (lambda d: d.update(calibration_config={"calibration_patterns": {"p": {"pattern_type": "charuco"}}}),
     "calibration_config.calibration_patterns.p.dimension"),
    (lambda d: d.update(calibration_config=[]), "calibration_config: expected an object"),
    (lambda d: d.update(calibration_config={"joints": ["elbow_joint"]}), "calibration_config.joints: expected"),
    (lambda d: d.update(calibration_config={"joints": {"elbow_joint": "position_bias"}}),
     "calibration_config.joints.elbow_joint: expected {params_to_calibrate"),
    (lambda d: d.update(calibration_config={"additional_tfs": {"mount": 3}}),
     "calibration_config.additional_tfs.mount: expected {parent_link"),
    (lambda d: d.update(calibration_config={"additional_tfs": "mount"}), "calibration_config.additional_tfs: expected"),
])
def test_malformed_values_are_named(tmp_path, edit, words):
    assert words in refused(tmp_path, edit)


def test_nesting_is_refused_before_anything_recurses(tmp_path):
    (tmp_path / "dataset.json").write_text("[" * 5000 + "]" * 5000)
    with pytest.raises(DatasetError, match="nested more than 32 levels"):
        load_dataset(str(tmp_path))
    deep = []
    for _ in range(200):
        deep = [deep]
    message = refused(tmp_path, lambda d: d["collections"]["000"]["data"]["cam"].update(header=deep))
    assert "collections.000.data.cam.header" in message and "nested more than 32 levels" in message


def test_a_refused_delete_rewrites_nothing(tmp_path):
    store = DatasetStore(str(tmp_path), {}, SENSORS)
    add(store)
    add(store, seed=1)
    before = (tmp_path / "dataset.json").read_bytes(), (tmp_path / "dataset.journal").read_bytes()
    store._texts["001"] = store._texts["001"].replace(b"cam_001.png", b"cam\\u0000001.png")  # as if loaded so
    with pytest.raises(DatasetError, match="collection '001' not deleted: data.cam.data_file"):
        store.delete_collection("001")
    after = (tmp_path / "dataset.json").read_bytes(), (tmp_path / "dataset.journal").read_bytes()
    assert after == before and len(store) == 2
    for key in (None, ["001"], {"k": 1}, 1.5, "x\x00"):
        with pytest.raises(DatasetError, match="does not exist"):
            store.delete_collection(key)
    assert (tmp_path / "dataset.journal").read_bytes() == before[1]


def test_the_store_names_an_unusable_folder(tmp_path):
    (tmp_path / "file").write_text("x")
    for folder in (tmp_path / "file", tmp_path / "file" / "sub"):
        with pytest.raises(DatasetError, match="is not a folder"):
            DatasetStore(str(folder), {}, SENSORS)
    with pytest.raises(DatasetError, match="expected a path"):
        DatasetStore(None, {}, SENSORS)


def test_the_store_refuses_collections_that_are_not_mappings(tmp_path):
    store = DatasetStore(str(tmp_path), {}, SENSORS)
    for data, labels in ((None, {}), ([], {}), ({}, "x")):
        with pytest.raises(DatasetError, match="collection '000': (data|labels): expected"):
            store.add_collection(data, labels, {})
    assert len(store) == 0


@pytest.mark.parametrize("part", ["additional_sensor_data", "patterns"])
def test_the_store_refuses_a_deep_section_that_no_reader_would_load(tmp_path, part):
    dataset = json.loads(json.dumps(write_dataset(tmp_path)))
    deep = "x"
    for _ in range(40):
        deep = [deep]
    dataset[part] = {"k": deep}
    (tmp_path / "dataset.json").write_text(json.dumps(dataset))
    before = (tmp_path / "dataset.json").read_bytes()
    with pytest.raises(DatasetError, match=f"{part}.k.*nested more than 32 levels deep"):
        DatasetStore(str(tmp_path), {}, SENSORS)
    assert (tmp_path / "dataset.json").read_bytes() == before


@pytest.mark.parametrize("text", ["lambda name: int(name) < " + "+".join(["1"] * 60000),
                                  "lambda name: int(name) < " + "+".join(["1"] * 2000),
                                  "lambda name: " + "not " * 60000 + "True", "lambda name: int(name) == 1\x00"])
def test_huge_or_deep_selections_are_refused_in_a_short_message(text):
    for select, items in ((select_collections, ["000", "001"]), (select_sensors, ["cam", "lidar"])):
        with pytest.raises(SelectionError) as err:
            select(text, items)
        assert len(str(err.value)) < 800 and "\n" not in str(err.value)


def test_a_60000_term_list_selection_works():
    keys = [f"{i:03d}" for i in range(20)]
    assert select_collections(",".join(str(i % 20) for i in range(60000)), keys) == keys


# --------------------------------------------------------------------- calibrate on bad datasets
@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    folder = tmp_path_factory.mktemp("demo")
    make_dataset(str(folder), n_collections=4, seed=3, labels="perfect", pattern_type="chessboard",
                 side_files=False)
    return folder


def run_calibrate(path, rf, capsys, monkeypatch, *flags):
    monkeypatch.setattr(calibrate, "make_progress", lambda args: (lambda rec: None))
    code = calibrate.main(["-json", str(path), "-rf", str(rf), "-mi", "2", *flags])
    return code, capsys.readouterr().err


@pytest.mark.parametrize("edit, words", [
    (lambda d: d["sensors"]["hand_camera"]["camera_info"].update(distortion_model="kannala"), "distortion_model"),
    (lambda d: d["sensors"]["hand_camera"]["camera_info"].update(K=[[600.0]]), "camera_info.K"),
    (lambda d: d["sensors"]["lidar3d"].update(chain=True), "sensors.lidar3d.chain"),
    (lambda d: d["sensors"]["world_camera"]["camera_info"].update(D="plumb"), "camera_info.D"),
])
def test_calibrate_refuses_a_bad_dataset_and_writes_its_results(demo, tmp_path, capsys, monkeypatch, edit, words):
    d = json.loads((demo / "dataset.json").read_text())
    edit(d)
    path = tmp_path / "dataset.json"
    path.write_text(json.dumps(d))
    for name in os.listdir(demo):
        if name.endswith(".pcd"):
            os.link(demo / name, tmp_path / name)
    code, err = run_calibrate(path, tmp_path / "r.json", capsys, monkeypatch)
    res = json.loads((tmp_path / "r.json").read_text())
    assert code == 2 and res["status"] == "failed" and words in res["message"], err
    assert "Traceback" not in err and words in err


def test_calibrate_results_file_folder_is_created_and_a_bad_one_is_one_line(demo, tmp_path, capsys, monkeypatch):
    rf = tmp_path / "new" / "folder" / "r.json"
    code, _ = run_calibrate(demo / "dataset.json", rf, capsys, monkeypatch)
    assert code in (0, 1, 3) and json.loads(rf.read_text())["status"]
    (tmp_path / "file").write_text("x")
    code, err = run_calibrate(demo / "dataset.json", tmp_path / "file" / "r.json", capsys, monkeypatch)
    lines = [l for l in err.splitlines() if l.startswith("calibrate: ")]
    assert code == 1 and len(lines) == 1 and "-rf (--results_file): cannot write" in lines[0]


def test_evaluate_names_a_camera_without_intrinsics(demo, tmp_path, capsys):
    from atom_rviz_calibration.cli import evaluate
    d = json.loads((demo / "dataset.json").read_text())
    del d["sensors"]["world_camera"]["camera_info"]
    (tmp_path / "dataset.json").write_text(json.dumps(d))
    assert evaluate.main(["-json", str(tmp_path / "dataset.json")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("evaluate: ") and "sensors.world_camera.camera_info: missing" in err
    assert len(err.splitlines()) == 1
