"""dataset: dataset.json + side files, structure checks naming collection and key, atomic saves."""
import json
import os

import numpy as np
import pytest

from atom_rviz_calibration.dataset import (collection_key, dataset_folder, load_dataset, load_sensor_data, read_image,
                                           read_pcd, save_dataset, write_image, write_pcd)
from atom_rviz_calibration.errors import AtomError, DatasetError
from dataset_helpers import cloud, image, write_dataset

# ------------------------------------------------------------------------------------ basics

def test_collection_key():
    assert [collection_key(i) for i in (0, 7, 42, 999, 1000, 12345)] == [
        "000", "007", "042", "999", "1000", "12345"]
    assert collection_key(np.int64(3)) == "003"
    for bad in (-1, 1.0, "3", True):
        with pytest.raises(DatasetError, match="collection index"):
            collection_key(bad)


def test_round_trip(tmp_path):
    dataset = write_dataset(tmp_path)
    loaded = load_dataset(str(tmp_path), check_files=True)
    assert loaded == json.loads(json.dumps(dataset))
    assert load_dataset(str(tmp_path / "dataset.json")) == loaded
    assert dataset_folder(str(tmp_path / "dataset.json")) == str(tmp_path)
    assert dataset_folder(str(tmp_path)) == str(tmp_path)
    assert np.array_equal(load_sensor_data(str(tmp_path), loaded, "001", "cam"), image(1))
    pts = load_sensor_data(str(tmp_path), loaded, "002", "lidar")
    assert set(pts) == {"x", "y", "z", "intensity", "ring"} and pts["ring"].dtype == np.uint16
    assert all(np.array_equal(pts[k], v) for k, v in cloud(seed=2).items())
    scan = load_sensor_data(str(tmp_path), loaded, "000", "scan")
    assert isinstance(scan["ranges"], np.ndarray) and scan["ranges"].tolist() == [1, 2, 3, 4, 5]
    assert scan["angle_min"] == -1.0


def _corrupt(tmp_path, edit):
    write_dataset(tmp_path)
    path = tmp_path / "dataset.json"
    dataset = json.loads(path.read_text())
    edit(dataset)
    path.write_text(json.dumps(dataset))
    return path


def _c(key):
    return lambda d: d["collections"][key]


BAD = [
    ("no collections", lambda d: d.pop("collections"), r"missing 'collections'"),
    ("no sensors", lambda d: d.pop("sensors"), r"missing 'sensors'"),
    ("unknown label sensor",
     lambda d: _c("001")(d)["labels"]["pattern_1"].update(ghost={"detected": False, "idxs": []}),
     r"collection '001': labels\.pattern_1\.ghost: label for unknown sensor 'ghost'; sensors: cam, lidar, scan"),
    ("non-numeric x",
     lambda d: _c("001")(d)["labels"]["pattern_1"]["cam"]["idxs"][2].update(x="12,5"),
     r"collection '001': labels\.pattern_1\.cam\.idxs\[2\]\.x: expected a finite number \(pixels\), got '12,5'"),
    ("NaN y", lambda d: _c("002")(d)["labels"]["pattern_1"]["cam"]["idxs"][0].update(y=float("nan")),
     r"collection '002': labels\.pattern_1\.cam\.idxs\[0\]\.y: expected a finite number \(pixels\), got nan"),
    ("missing x", lambda d: _c("000")(d)["labels"]["pattern_1"]["cam"]["idxs"][1].pop("x"),
     r"collection '000': labels\.pattern_1\.cam\.idxs\[1\]\.x: expected a finite number"),
    ("lidar index", lambda d: _c("000")(d)["labels"]["pattern_1"]["lidar"]["idxs"].__setitem__(3, 2.5),
     r"collection '000': labels\.pattern_1\.lidar\.idxs\[3\]: expected a point index"),
    ("limit index", lambda d: _c("000")(d)["labels"]["pattern_1"]["lidar"].update(idxs_limit_points=[-1]),
     r"collection '000': labels\.pattern_1\.lidar\.idxs_limit_points\[0\]: expected a point index"),
    ("detected", lambda d: _c("000")(d)["labels"]["pattern_1"]["scan"].update(detected="yes"),
     r"collection '000': labels\.pattern_1\.scan\.detected: expected true or false"),
    ("unknown data sensor", lambda d: _c("002")(d)["data"].update(ghost={}),
     r"collection '002': data\.ghost: data for unknown sensor 'ghost'"),
    ("label without data", lambda d: _c("001")(d)["data"].pop("scan"),
     r"collection '001': labels\.pattern_1\.scan: label for sensor 'scan' that has no data"),
    ("quat", lambda d: _c("001")(d)["transforms"]["world-ee"].update(quat=[0, 0, 1]),
     r"collection '001': transforms\.world-ee\.quat: expected 4 finite numbers"),
    ("zero quat", lambda d: _c("001")(d)["transforms"]["world-ee"].update(quat=[0, 0, 0, 0]),
     r"collection '001': transforms\.world-ee\.quat: is all zeros"),
    ("trans", lambda d: _c("000")(d)["transforms"]["world-ee"].update(trans=["a", 0, 0]),
     r"collection '000': transforms\.world-ee\.trans: expected 3 finite numbers"),
    ("missing labels", lambda d: _c("001")(d).pop("labels"), r"collection '001': missing 'labels'"),
    ("bad key", lambda d: d["collections"].update(abc=d["collections"]["000"]),
     r"collection 'abc': key must be a zero-padded number"),
    ("modality", lambda d: d["sensors"]["lidar"].update(modality="radar"),
     r"sensors\.lidar\.modality: expected one of rgb, depth, lidar3d, lidar2d, got 'radar'"),
    ("data_file path", lambda d: _c("000")(d)["data"]["cam"].update(data_file="../x.png"),
     r"collection '000': data\.cam\.data_file: expected a plain file name"),
]


@pytest.mark.parametrize("name, edit, match", BAD, ids=[b[0] for b in BAD])
def test_bad_dataset_names_collection_and_key(tmp_path, name, edit, match):
    path = _corrupt(tmp_path, edit)
    with pytest.raises(DatasetError, match=match) as info:
        load_dataset(str(path))
    assert str(path) in str(info.value) and isinstance(info.value, AtomError)


def test_every_error_listed(tmp_path):
    def edit(d):
        _c("000")(d)["labels"]["pattern_1"]["cam"]["idxs"][0]["x"] = None
        _c("002")(d)["transforms"]["world-ee"]["trans"] = [0]
    with pytest.raises(DatasetError) as info:
        load_dataset(str(_corrupt(tmp_path, edit)))
    assert "collection '000'" in str(info.value) and "collection '002'" in str(info.value)


def test_truncated_file(tmp_path):
    save_dataset(write_dataset(tmp_path), str(tmp_path))  # a second save makes the .bak
    path = tmp_path / "dataset.json"
    text = path.read_text()
    path.write_text(text[:len(text) // 2])
    with pytest.raises(DatasetError, match=r"invalid JSON at line 1, column \d+: .*truncated\?\)"
                                           r"; the previous version is in .*dataset\.json\.bak"):
        load_dataset(str(path))


def test_invalid_json_line_and_column(tmp_path):
    path = tmp_path / "dataset.json"
    path.write_text('{\n  "sensors": {},\n  "collections": {"000" {}}\n}\n')
    with pytest.raises(DatasetError, match=r"dataset\.json: invalid JSON at line 3, column 25: Expecting ':'"):
        load_dataset(str(tmp_path))


def test_not_an_object_and_missing_file(tmp_path):
    (tmp_path / "dataset.json").write_text("[1, 2]")
    with pytest.raises(DatasetError, match="expected a JSON object at the top level"):
        load_dataset(str(tmp_path))
    with pytest.raises(DatasetError, match=r"cannot read dataset .*nowhere"):
        load_dataset(str(tmp_path / "nowhere" / "dataset.json"))


def test_missing_side_file(tmp_path):
    dataset = write_dataset(tmp_path)
    os.remove(tmp_path / "cam_001.png")
    load_dataset(str(tmp_path))  # checked lazily by default
    with pytest.raises(DatasetError, match=r"collection '001': data\.cam\.data_file: side file "
                                           r"'cam_001\.png' not found"):
        load_dataset(str(tmp_path), check_files=True)
    with pytest.raises(DatasetError, match=r"collection '001', sensor 'cam': side file 'cam_001\.png' "
                                           r"not found in"):
        load_sensor_data(str(tmp_path), dataset, "001", "cam")


def test_load_sensor_data_bad_requests(tmp_path):
    dataset = write_dataset(tmp_path, n=2)
    with pytest.raises(DatasetError, match=r"collection '005' does not exist; existing: 000-001"):
        load_sensor_data(str(tmp_path), dataset, "005", "cam")
    with pytest.raises(DatasetError, match=r"collection '000' has no data for sensor 'radar'"):
        load_sensor_data(str(tmp_path), dataset, "000", "radar")
    (tmp_path / "lidar_001.pcd").write_bytes(b"not a pcd")
    with pytest.raises(DatasetError, match=r"collection '001', sensor 'lidar': .*lidar_001\.pcd"):
        load_sensor_data(str(tmp_path), dataset, "001", "lidar")


def test_rgb_from_grey_or_bgra_side_file(tmp_path):
    dataset = write_dataset(tmp_path, n=1)
    grey = np.arange(24, dtype=np.uint8).reshape(4, 6)
    write_image(str(tmp_path), "cam_000.png", grey)
    out = load_sensor_data(str(tmp_path), dataset, "000", "cam")
    assert out.shape == (4, 6, 3) and out.dtype == np.uint8 and np.array_equal(out[..., 1], grey)
    write_image(str(tmp_path), "cam_000.png", np.dstack([image(), np.full((4, 6), 255, np.uint8)]))
    assert np.array_equal(load_sensor_data(str(tmp_path), dataset, "000", "cam"), image())


# -------------------------------------------------------------------------------------- saving

def test_save_keeps_backup_and_refuses_nan(tmp_path):
    dataset = write_dataset(tmp_path, n=2)
    first = (tmp_path / "dataset.json").read_bytes()
    dataset["collections"].pop("001")
    save_dataset(dataset, str(tmp_path / "dataset.json"))
    assert (tmp_path / "dataset.json.bak").read_bytes() == first
    assert list(load_dataset(str(tmp_path))["collections"]) == ["000"]
    second = (tmp_path / "dataset.json").read_bytes()
    dataset["collections"]["000"]["labels"]["pattern_1"]["cam"]["idxs"][1]["x"] = float("nan")
    with pytest.raises(DatasetError, match=r"collections\.000\.labels\.pattern_1\.cam\.idxs\[1\]\.x: nan"):
        save_dataset(dataset, str(tmp_path))
    assert (tmp_path / "dataset.json").read_bytes() == second
    dataset["collections"]["000"]["labels"]["pattern_1"]["cam"]["idxs"][1]["x"] = object()
    with pytest.raises(DatasetError, match=r"idxs\[1\]\.x: a object"):
        save_dataset(dataset, str(tmp_path))


def test_save_converts_numpy(tmp_path):
    dataset = {"sensors": {}, "collections": {}, "extra": {"a": np.arange(3), "b": np.float32(0.5)}}
    save_dataset(dataset, str(tmp_path))
    assert load_dataset(str(tmp_path))["extra"] == {"a": [0, 1, 2], "b": 0.5}


# ------------------------------------------------------------------------------- side files

def test_images(tmp_path):
    depth = np.random.default_rng(1).integers(0, 65535, (5, 7), dtype=np.uint16)
    write_image(str(tmp_path), "d.png", depth)
    out = read_image(str(tmp_path), {"data_file": "d.png"})
    assert out.dtype == np.uint16 and np.array_equal(out, depth)
    assert np.array_equal(read_image(str(tmp_path), "d.png"), depth)
    metres = np.random.default_rng(2).uniform(0.3, 5, (5, 7)).astype(np.float32)
    metres[1, 2] = np.nan  # no return
    write_image(str(tmp_path), "m.tiff", metres)
    np.testing.assert_array_equal(read_image(str(tmp_path), "m.tiff"), metres)  # NaN == NaN here (numpy 1.17)
    for name, img, match in [("x.jpg", image(), r"must be a \.png"),
                             ("x.tiff", depth, "float32 array"),
                             ("../x.png", image(), "plain file name"),
                             ("x.png", image().astype(np.float32), "uint8/uint16"),
                             ("x.png", np.zeros((4, 6, 2), np.uint8), "uint8/uint16"),
                             ("x.png", [[1]], "uint8/uint16")]:
        with pytest.raises(DatasetError, match=match):
            write_image(str(tmp_path), name, img)
    (tmp_path / "bad.png").write_bytes(b"\x89PNG garbage")
    with pytest.raises(DatasetError, match="not a readable image"):
        read_image(str(tmp_path), "bad.png")
    assert sorted(os.listdir(tmp_path)) == ["bad.png", "d.png", "m.tiff"]  # no temp files left


def test_pcd_round_trip_and_errors(tmp_path):
    path = str(tmp_path / "c.pcd")
    pts = cloud(1000)
    pts["normal"] = np.ones((1000, 3), np.float64)  # COUNT 3
    write_pcd(path, pts)
    head = open(path, "rb").read(300)
    assert b"FIELDS x y z intensity ring normal\nSIZE 4 4 4 4 2 8\nTYPE F F F F U F\nCOUNT 1 1 1 1 1 3" in head
    out = read_pcd(path)
    assert list(out) == list(pts) and all(np.array_equal(out[k], v) and out[k].dtype == v.dtype
                                          for k, v in pts.items())
    blob = open(path, "rb").read()
    with open(path, "wb") as f:
        f.write(blob[:-10])
    with pytest.raises(DatasetError, match=r"c\.pcd: truncated"):
        read_pcd(path)
    for arrays, match in [({}, "non-empty dict"), ({"x": np.zeros(3), "y": np.zeros(2)}, "has 2 points"),
                          ({"x": np.zeros(3, dtype=bool)}, "float/int"),
                          ({"x y": np.zeros(3)}, "without spaces")]:
        with pytest.raises(DatasetError, match=match):
            write_pcd(path, arrays)
    with pytest.raises(DatasetError, match="cannot read point cloud"):
        read_pcd(str(tmp_path / "none.pcd"))


def test_pcd_ascii_and_unsupported(tmp_path):
    path = tmp_path / "a.pcd"
    head = "VERSION 0.7\nFIELDS x y _ ring\nSIZE 4 4 1 2\nTYPE F F U U\nCOUNT 1 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\n"
    path.write_text(head + "DATA ascii\n1.5 2 0 3\n-1 0.25 0 7\n")
    out = read_pcd(str(path))
    assert list(out) == ["x", "y", "ring"]  # padding "_" dropped
    assert out["x"].tolist() == [1.5, -1.0] and out["ring"].tolist() == [3, 7]
    path.write_text(head + "DATA binary_compressed\n")
    with pytest.raises(DatasetError, match="binary_compressed' is not supported"):
        read_pcd(str(path))
    path.write_text("VERSION 0.7\nFIELDS x\nSIZE 3\nTYPE F\nPOINTS 1\nDATA binary\n")
    with pytest.raises(DatasetError, match="malformed PCD header"):
        read_pcd(str(path))
    path.write_text("VERSION 0.7\nFIELDS x\n")
    with pytest.raises(DatasetError, match="no DATA line"):
        read_pcd(str(path))
