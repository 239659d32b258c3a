"""dataset.DatasetStore: the incremental store (restart, delete, threads, failed saves, SIGKILL mid-save)."""
import json
import os
import random
import signal
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest

from atom_rviz_calibration.dataset import DatasetStore, collection_key, load_dataset, load_sensor_data
from atom_rviz_calibration.dataset import file as ds
from atom_rviz_calibration.errors import DatasetError
from dataset_helpers import SENSORS, add, cloud, collection_parts, image

# ------------------------------------------------------------------------------------- store

def test_store_add_restart_delete(tmp_path):
    store = DatasetStore(str(tmp_path / "ds"), {"world_link": "world"}, SENSORS)
    assert store.keys() == [] and store.next_key() == "000"
    assert [add(store, seed=i) for i in range(3)] == ["000", "001", "002"]
    folder = tmp_path / "ds"
    assert {"cam_001.png", "lidar_002.pcd", "dataset.json", "dataset.journal"} <= set(os.listdir(folder))
    on_disk = load_dataset(str(folder), check_files=True)  # dataset.json + the journal's saves
    assert on_disk["_metadata"]["collections_count"] == 3
    assert on_disk["collections"]["001"]["data"]["cam"]["data_file"] == "cam_001.png"
    assert on_disk["calibration_config"] == {"world_link": "world"}
    assert np.array_equal(load_sensor_data(str(folder), on_disk, "002", "cam"), image(2))

    store.delete_collection("001")
    assert store.keys() == ["000", "002"] and not (folder / "cam_001.png").exists()
    with pytest.raises(DatasetError, match=r"collection '001' does not exist; existing: 000, 002"):
        store.delete_collection("001")
    assert add(store) == "003"  # never reused
    store.delete_collection(3)  # an int is a key too
    with pytest.raises(DatasetError, match=r"collection '007' does not exist; existing: 000, 002"):
        store.delete_collection("007")

    store.close()  # compacts: dataset.json alone holds everything, the previous one is the .bak
    assert sorted(json.loads((folder / "dataset.json").read_text())["collections"]) == ["000", "002"]
    assert (folder / "dataset.json.bak").exists()
    restarted = DatasetStore(str(folder), {"world_link": "world"}, {"cam": SENSORS["cam"]})
    assert restarted.keys() == ["000", "002"] and restarted.next_key() == "004"  # 003 was used: not reused
    assert set(restarted.dataset["sensors"]) == set(SENSORS)  # old sensors stay described
    assert json.loads(restarted.to_json())["collections"].keys() == {"000", "002"}
    # get_dataset tells the panel where dataset.json is (calibrate -json); the file does not store it.
    assert json.loads(restarted.to_json())["_metadata"]["dataset_file"] == str(folder / "dataset.json")
    assert "dataset_file" not in load_dataset(str(folder))["_metadata"]
    assert len(restarted) == 2


def test_store_dataset_property_is_a_copy(tmp_path):
    store = DatasetStore(str(tmp_path), {}, SENSORS)
    add(store)
    store.dataset["collections"].clear()
    assert store.keys() == ["000"]


@pytest.mark.parametrize("edit, match", [
    (lambda d, l, t: l["pattern_1"].update(ghost={"detected": False, "idxs": []}),
     r"collection '000': labels\.pattern_1\.ghost: label for unknown sensor 'ghost'"),
    (lambda d, l, t: l["pattern_1"]["cam"]["idxs"][0].update(x=float("nan")),
     r"collection '000': cannot save labels\.pattern_1\.cam\.idxs\[0\]\.x: nan"),
    (lambda d, l, t: t["world-ee"].update(quat=[1, 2]), r"collection '000': transforms\.world-ee\.quat"),
    (lambda d, l, t: d["cam"].update(data_file="other.png"),
     r"collection '000': data\.cam\.data_file 'other\.png' is neither in side_files"),
])
def test_store_rejects_bad_collection_and_stays_unchanged(tmp_path, edit, match):
    store = DatasetStore(str(tmp_path), {}, SENSORS)
    data, labels, transforms, joints = collection_parts()
    edit(data, labels, transforms)
    with pytest.raises(DatasetError, match=match):
        store.add_collection(data, labels, transforms, joints,
                             side_files={"cam_{key}.png": image(), "lidar_{key}.pcd": cloud()})
    assert store.keys() == [] and os.listdir(tmp_path) == []
    assert add(store) == "000"  # the failed attempt did not use up a key


def test_store_side_file_type_and_clash(tmp_path):
    store = DatasetStore(str(tmp_path), {}, SENSORS)
    add(store)
    data, labels, transforms, joints = collection_parts()
    with pytest.raises(DatasetError, match=r"side file 'cam_000\.png' already belongs to another"):
        store.add_collection(data, labels, transforms, side_files={
            "cam_000.png": image(), "cam_{key}.png": image(), "lidar_{key}.pcd": cloud()})
    with pytest.raises(DatasetError, match=r"side file 'lidar_001\.pcd': expected an image array for "
                                           r"\.png/\.tiff or a dict of arrays for \.pcd"):
        store.add_collection(data, labels, transforms, side_files={
            "cam_{key}.png": image(), "lidar_{key}.pcd": image()})
    assert store.keys() == ["000"] and not (tmp_path / "cam_001.png").exists()


def test_store_scan_non_finite_ranges(tmp_path):
    store = DatasetStore(str(tmp_path), {}, SENSORS)
    data, labels, transforms, joints = collection_parts()
    data["scan"]["ranges"] = np.array([1.0, np.inf, np.nan, -np.inf, 2.0])
    store.add_collection(data, labels, transforms, side_files={"cam_{key}.png": image(),
                                                               "lidar_{key}.pcd": cloud()})
    assert load_dataset(str(tmp_path))["collections"]["000"]["data"]["scan"]["ranges"] == [1, 0, 0, 0, 2]
    assert data["scan"]["ranges"][1] == np.inf  # the caller's message is not modified


def test_store_refuses_corrupt_existing_dataset(tmp_path):
    (tmp_path / "dataset.json").write_text('{"sensors": {}, "collections": {"000": ')
    with pytest.raises(DatasetError, match="truncated"):
        DatasetStore(str(tmp_path), {}, SENSORS)
    assert (tmp_path / "dataset.json").read_text().endswith('"000": ')  # not overwritten


class _FullDisk:
    """The os module for the journal, whose writes stop after ``room`` bytes with ENOSPC."""

    def __init__(self, room):
        self.room = room

    def write(self, fd, data):
        if self.room <= 0:
            raise OSError(28, "No space left on device")
        n = os.write(fd, bytes(data[:self.room]))
        self.room -= n
        return n

    def __getattr__(self, name):
        return getattr(os, name)


@pytest.mark.parametrize("room", [0, 100])
def test_store_failed_save_rolls_back(tmp_path, monkeypatch, room):
    from atom_rviz_calibration.dataset import journal
    store = DatasetStore(str(tmp_path), {}, SENSORS)
    add(store)
    before = (tmp_path / "dataset.journal").read_bytes()
    monkeypatch.setattr(journal, "os", _FullDisk(room))  # a record torn by a full disk is cut off again
    with pytest.raises(OSError, match="No space left"):
        add(store, seed=1)
    with pytest.raises(OSError, match="No space left"):
        store.delete_collection("000")
    monkeypatch.undo()
    assert store.keys() == ["000"] and (tmp_path / "dataset.journal").read_bytes() == before
    assert not (tmp_path / "cam_001.png").exists() and (tmp_path / "cam_000.png").exists()
    assert add(store) == "001" and store.revision == 2
    assert sorted(DatasetStore(str(tmp_path), {}, SENSORS).keys()) == ["000", "001"]


def test_failed_compaction_loses_nothing(tmp_path, monkeypatch):
    store = DatasetStore(str(tmp_path), {}, SENSORS)
    add(store)
    store.compact()
    before = (tmp_path / "dataset.json").read_bytes()
    add(store, seed=1)

    def full_disk(*args):
        raise OSError(28, "No space left on device")
    monkeypatch.setattr(ds, "atomic_write_chunks", full_disk)
    with pytest.raises(OSError, match="No space left"):
        store.compact()
    monkeypatch.undo()
    assert (tmp_path / "dataset.json").read_bytes() == before
    assert sorted(load_dataset(str(tmp_path))["collections"]) == ["000", "001"]  # the journal still has 001
    assert add(store, seed=2) == "002"
    assert sorted(DatasetStore(str(tmp_path), {}, SENSORS).keys()) == ["000", "001", "002"]


def test_concurrent_adds_never_corrupt(tmp_path):
    store = DatasetStore(str(tmp_path), {}, SENSORS)
    keys, errors = [], []

    def worker(seed):
        try:
            for i in range(6):
                keys.append(add(store, seed=seed * 10 + i))
                store.to_json()
                store.keys()
        except Exception as exc:  # collected and asserted on below
            errors.append(exc)
    threads = [threading.Thread(target=worker, args=(t,)) for t in range(5)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=60)
    assert errors == []
    assert sorted(keys) == [collection_key(i) for i in range(30)]
    on_disk = load_dataset(str(tmp_path), check_files=True)
    assert sorted(on_disk["collections"]) == sorted(keys)


WRITER = textwrap.dedent("""
    import sys
    import numpy as np
    sys.path[:0] = sys.argv[2].split("|")
    import dataset_helpers as t
    from atom_rviz_calibration.dataset import DatasetStore
    import cv2  # noqa: F401  (loaded before "ready", so the kill lands among saves, not imports)
    idle = float(sys.argv[3])
    store = DatasetStore(sys.argv[1], {}, t.SENSORS, compact_idle=None if idle != idle else idle)
    print("ready", flush=True)
    while True:
        print(t.add(store, n_idxs=20000), flush=True)
""")

# A writer on a 1 000-collection demo-like dataset (testing.bulk), compacting (rewriting ~30 MB) as
# often as it can, so kills land in saves, in deletes and in compactions.
BIG_WRITER = textwrap.dedent("""
    import sys
    sys.path[:0] = sys.argv[2].split("|")
    import numpy as np
    from atom_rviz_calibration.dataset import DatasetStore
    from atom_rviz_calibration.testing.bulk import demo_parts
    parts = demo_parts(templates=1)
    data, labels, transforms, joints = parts["collections"][0]
    store = DatasetStore(sys.argv[1], parts["calibration_config"], parts["sensors"], parts["patterns"],
                         compact_idle=0.0)
    image = np.zeros((48, 64, 3), np.uint8)
    side = {"hand_camera_{key}.png": image, "world_camera_{key}.png": image, "lidar3d_{key}.pcd": parts["clouds"][0]}
    print("ready", flush=True)
    i = 0
    while True:
        key = store.add_collection(data, labels, transforms, joints, side)
        print("saved", key, flush=True)
        i += 1
        if i % 3 == 0:
            print("deleting", key, flush=True)  # from here until "deleted" either outcome is right
            store.delete_collection(key)
            print("deleted", key, flush=True)
""")


def _paths():
    here = os.path.dirname(os.path.abspath(__file__))
    return "|".join([here] + [p for p in sys.path if p])


def _kill_rounds(folder, script, args, rounds, rng, delays=(0.3, 1.5)):
    """Run ``script`` on ``folder`` and SIGKILL it at a random moment, ``rounds`` times; after each kill
    the dataset on disk must load with its side files and hold every collection acknowledged (and
    none acknowledged deleted). Returns ``(saved, deleted)`` over all rounds."""
    saved, deleted = set(), set()
    for _ in range(rounds):
        proc = subprocess.Popen([sys.executable, "-c", script, folder, _paths()] + args, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True)
        assert proc.stdout.readline().strip() == "ready", proc.stderr.read()
        time.sleep(rng.uniform(*delays))
        proc.send_signal(signal.SIGKILL)
        out, _ = proc.communicate(timeout=30)
        in_flight = set()
        for line in out.splitlines():
            words = line.split()
            if words[:1] == ["deleting"]:
                in_flight.add(words[1])
            elif words[:1] == ["deleted"]:
                deleted.add(words[1])
                saved.discard(words[1])
                in_flight.discard(words[1])
            elif words:
                saved.add(words[-1])
        saved -= in_flight  # killed during its delete: kept or deleted are both right
        if not saved and not os.path.exists(os.path.join(folder, "dataset.json")):
            continue  # killed before its first save: nothing to lose yet
        on_disk = set(load_dataset(folder, check_files=True)["collections"])
        assert saved <= on_disk, f"acknowledged collections lost: {sorted(saved - on_disk)}"
        assert not deleted & on_disk, f"acknowledged deletes undone: {sorted(deleted & on_disk)}"
        restarted = DatasetStore(folder, {}, {})  # what the node's restart reads; it agrees with the readers
        assert set(restarted.keys()) == on_disk
        restarted.close(compact=False)
    return saved, deleted


@pytest.mark.parametrize("compact_idle", [None, 0.0])
def test_sigkill_mid_save_never_loses_a_collection(tmp_path, compact_idle):
    """SIGKILL a writer at random moments, restart it on the same folder, several times: the dataset
    on disk always loads, with its side files, and holds every collection ever reported saved."""
    folder = str(tmp_path / "ds")
    saved, _ = _kill_rounds(folder, WRITER, [str(compact_idle if compact_idle is not None else "nan")], 3,
                            random.Random(11))
    DatasetStore(folder, {}, SENSORS)  # a restart clears the temp files of killed writes
    assert [f for f in os.listdir(folder) if f.endswith(".tmp")] == []
    # the writer really was saving (collections of ~170 kB each) when killed
    assert len(saved) >= 6


def test_sigkill_on_a_1000_collection_dataset(tmp_path):
    """The same at scale: 1 000 collections (~30 MB of dataset.json) with saves, deletes and
    compactions under way; nothing acknowledged is lost and the 1 000 stay intact."""
    from atom_rviz_calibration.testing.bulk import bulk_dataset
    folder = str(tmp_path / "big")
    bulk_dataset(folder, 1000)
    saved, deleted = _kill_rounds(folder, BIG_WRITER, [], 4, random.Random(5), delays=(1.0, 4.0))
    assert len(saved) >= 3  # (a shared machine may be slow: the bound is low, the kills are what count)
    on_disk = load_dataset(folder, check_files=True)["collections"]
    assert {f"{i:03d}" for i in range(1000)} <= set(on_disk)
    assert on_disk["999"]["labels"] and on_disk["999"]["data"]["lidar3d"]["data_file"] == "lidar3d_999.pcd"
