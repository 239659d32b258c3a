"""The store's journal and compaction: readers see journalled saves, torn and damaged records, lineage,
compaction while saving, idle compaction, foreign and hand-edited dataset.json, the summary."""
import json
import os
import threading
import time

import pytest

from atom_rviz_calibration.dataset import DatasetStore, load_dataset
from atom_rviz_calibration.dataset import file as ds
from atom_rviz_calibration.dataset import journal
from atom_rviz_calibration.dataset.split import split_dataset
from atom_rviz_calibration.errors import DatasetError
from dataset_helpers import SENSORS, add, write_dataset

JOURNAL = "dataset.journal"


def test_readers_see_journalled_saves_and_deletes_before_compaction(tmp_path):
    store = DatasetStore(str(tmp_path), {"world_link": "world"}, SENSORS)
    for i in range(3):
        add(store, seed=i)
    store.delete_collection("001")
    on_disk = json.loads((tmp_path / "dataset.json").read_text())
    assert on_disk["collections"] == {}  # dataset.json itself is only rewritten by compaction
    d = load_dataset(str(tmp_path), check_files=True)  # what calibrate and evaluate read
    assert sorted(d["collections"]) == ["000", "002"] and d["_metadata"]["collections_count"] == 2
    assert d["calibration_config"] == {"world_link": "world"}
    assert json.loads(store.to_json())["collections"] == d["collections"]
    store.close()
    plain = json.loads((tmp_path / "dataset.json").read_text())  # ATOM's json.load sees it all now
    assert sorted(plain["collections"]) == ["000", "002"] and plain["_metadata"]["version"] == "3.0"
    assert plain["collections"] == d["collections"]
    header, records, _ = journal.read_journal((tmp_path / JOURNAL).read_bytes(), JOURNAL)
    assert records == [] and header["base_seq"] == 4 == plain["_metadata"]["journal"]["seq"]


def test_a_torn_last_record_is_ignored_and_cut_off(tmp_path):
    store = DatasetStore(str(tmp_path), {}, SENSORS)
    add(store)
    add(store, seed=1)
    store.close(compact=False)
    path = tmp_path / JOURNAL
    good = path.read_bytes()
    path.write_bytes(good + good.splitlines(keepends=True)[-1][:-40])  # a third record killed mid-append
    assert sorted(load_dataset(str(tmp_path))["collections"]) == ["000", "001"]
    assert path.read_bytes() != good  # a reader never repairs
    store = DatasetStore(str(tmp_path), {}, SENSORS)
    assert store.keys() == ["000", "001"] and path.read_bytes() == good  # the writer cuts it
    assert add(store, seed=2) == "002"
    assert sorted(load_dataset(str(tmp_path))["collections"]) == ["000", "001", "002"]


def test_a_damaged_record_before_intact_ones_is_refused_by_name(tmp_path):
    store = DatasetStore(str(tmp_path), {}, SENSORS)
    for i in range(3):
        add(store, seed=i)
    store.close(compact=False)
    path = tmp_path / JOURNAL
    lines = path.read_bytes().splitlines(keepends=True)
    lines[2] = lines[2].replace(b'"op": "add"', b'"op": "adx"')  # checksum no longer matches
    path.write_bytes(b"".join(lines))
    before = (tmp_path / "dataset.json").read_bytes()
    for opener in (lambda: load_dataset(str(tmp_path)), lambda: DatasetStore(str(tmp_path), {}, SENSORS)):
        with pytest.raises(DatasetError, match=r"dataset.journal: line 3 is damaged .* intact records follow"):
            opener()
    assert (tmp_path / "dataset.json").read_bytes() == before and path.read_bytes() == b"".join(lines)


def test_a_journal_of_another_dataset_is_refused(tmp_path):
    store = DatasetStore(str(tmp_path), {}, SENSORS)
    add(store)
    store.close(compact=False)
    write_dataset(str(tmp_path), 2)  # dataset.json replaced by another program's
    with pytest.raises(DatasetError, match="belongs to another dataset.json"):
        load_dataset(str(tmp_path))
    with pytest.raises(DatasetError, match="belongs to another dataset.json"):
        DatasetStore(str(tmp_path), {}, SENSORS)
    os.remove(tmp_path / "dataset.json")
    with pytest.raises(DatasetError, match="dataset.journal is there but .*dataset.json is not"):
        DatasetStore(str(tmp_path), {}, SENSORS)


def test_a_foreign_dataset_is_adopted_once_and_a_hand_edit_is_checked(tmp_path):
    written = write_dataset(str(tmp_path), 3)
    store = DatasetStore(str(tmp_path), {}, SENSORS)  # rewritten in the store's form, same content
    assert store.revision == 1 and not store.summary(1)["full"]
    meta = json.loads((tmp_path / "dataset.json").read_text())["_metadata"]
    assert isinstance(meta["journal"]["id"], str) and isinstance(meta["journal"]["crc32"], int)
    assert load_dataset(str(tmp_path))["collections"] == json.loads(json.dumps(written["collections"]))
    store.close()
    text = (tmp_path / "dataset.json").read_text()
    (tmp_path / "dataset.json").write_text(text.replace('"x": 1.5', '"x": "abc"', 1))  # edited by hand
    for opener in (lambda: DatasetStore(str(tmp_path), {}, SENSORS), lambda: load_dataset(str(tmp_path))):
        with pytest.raises(DatasetError, match=r"collection '000': labels\.pattern_1\.cam\.idxs\[0\]\.x: expected "
                                               r"a finite number"):
            opener()
    (tmp_path / "dataset.json").write_text(text)  # as compacted: read without checking every collection again
    assert load_dataset(str(tmp_path)) == json.loads(text)


def test_saves_during_a_compaction_are_kept(tmp_path, monkeypatch):
    store = DatasetStore(str(tmp_path), {}, SENSORS)
    add(store)
    writing, release = threading.Event(), threading.Event()
    real = ds.atomic_write_chunks

    def slow(path, chunks):
        writing.set()
        release.wait(10)
        return real(path, chunks)
    monkeypatch.setattr(ds, "atomic_write_chunks", slow)
    t = threading.Thread(target=store.compact)
    t.start()
    assert writing.wait(10)
    assert add(store, seed=1) == "001"  # not blocked by the compaction's write
    store.delete_collection("000")
    release.set()
    t.join(10)
    assert sorted(json.loads((tmp_path / "dataset.json").read_text())["collections"]) == ["000"]  # the snapshot
    _, records, _ = journal.read_journal((tmp_path / JOURNAL).read_bytes(), JOURNAL)
    assert [(r["op"], r["key"]) for r in records] == [("add", "001"), ("delete", "000")]
    assert sorted(load_dataset(str(tmp_path))["collections"]) == ["001"]
    assert DatasetStore(str(tmp_path), {}, SENSORS).keys() == ["001"]


def test_a_kill_between_dataset_json_and_journal_replacement_loses_nothing(tmp_path, monkeypatch):
    store = DatasetStore(str(tmp_path), {}, SENSORS)
    for i in range(3):
        add(store, seed=i)

    def killed(*args):
        raise KeyboardInterrupt  # stands for SIGKILL right after dataset.json was replaced
    monkeypatch.setattr(journal.Journal, "start", killed)
    with pytest.raises(KeyboardInterrupt):
        store.compact()
    monkeypatch.undo()
    assert json.loads((tmp_path / "dataset.json").read_text())["_metadata"]["journal"]["seq"] == 3
    _, records, _ = journal.read_journal((tmp_path / JOURNAL).read_bytes(), JOURNAL)
    assert len(records) == 3  # the old journal, all of it already in dataset.json
    assert sorted(load_dataset(str(tmp_path))["collections"]) == ["000", "001", "002"]
    again = DatasetStore(str(tmp_path), {}, SENSORS)
    assert again.keys() == ["000", "001", "002"] and add(again, seed=3) == "003"
    assert sorted(load_dataset(str(tmp_path))["collections"]) == ["000", "001", "002", "003"]


def test_idle_compaction_and_keys_never_reused_across_restarts(tmp_path):
    logged = []
    store = DatasetStore(str(tmp_path), {}, SENSORS, compact_idle=0.2, log=logged.append)
    add(store)
    add(store, seed=1)
    store.delete_collection("001")
    deadline = time.time() + 20
    while time.time() < deadline and store.dirty():
        time.sleep(0.05)
    assert sorted(json.loads((tmp_path / "dataset.json").read_text())["collections"]) == ["000"]
    assert not store.dirty() and logged == []
    store.close()
    assert DatasetStore(str(tmp_path), {}, SENSORS).next_key() == "002"


def test_sensor_updates_are_written_with_the_next_save(tmp_path):
    sensors = {k: dict(v) for k, v in SENSORS.items()}
    cam = sensors["cam"].pop("camera_info")
    store = DatasetStore(str(tmp_path), {}, sensors)
    add(store)
    store.update_sensors({"cam": {**SENSORS["cam"], "camera_info": cam}})
    add(store, seed=1)
    store.close(compact=False)
    assert load_dataset(str(tmp_path))["sensors"]["cam"]["camera_info"] == cam
    assert DatasetStore(str(tmp_path), {}, {}).dataset["sensors"]["cam"]["camera_info"] == cam


def test_summary_full_incremental_and_statuses(tmp_path):
    store = DatasetStore(str(tmp_path), {}, SENSORS, {"pattern_1": {"corners": [{"id": i} for i in range(4)]}})
    assert store.revision == 0 and store.summary(0)["rows_json"] == "[]"
    add(store)
    add(store, seed=1)
    full = store.summary(0)
    rows = json.loads(full["rows_json"])
    assert full["full"] and full["revision"] == 2 and full["n_collections"] == 2
    assert [r["key"] for r in rows] == ["000", "001"] and rows[0]["stamp"] == 10.0
    # cam: 3 of the pattern's 4 corners; lidar: detected; scan: not detected
    assert rows[0]["sensors"] == {"cam": "partial", "lidar": "detected", "scan": "not_detected"}
    assert rows[0]["points"]["lidar"] == 5 and rows[0]["complete"] is False
    store.delete_collection("000")
    add(store, seed=2)
    since = store.summary(2)
    assert not since["full"] and since["removed"] == ["000"] and since["revision"] == 4
    assert [r["key"] for r in json.loads(since["rows_json"])] == ["002"]
    assert store.summary(4)["rows_json"] == "[]" and store.summary(4)["removed"] == []
    assert store.summary(99)["full"]  # a revision this store never had (another run): everything
    store.close(compact=False)
    again = DatasetStore(str(tmp_path), {}, SENSORS)
    assert again.revision == 4 and again.summary(3)["full"]  # changes before this run are not remembered
    assert [r["key"] for r in json.loads(again.summary(0)["rows_json"])] == ["001", "002"]


def test_split_dataset_gives_each_collection_and_its_text(tmp_path):
    write_dataset(str(tmp_path), 3)
    text = (tmp_path / "dataset.json").read_text()
    events = list(split_dataset(text, "f"))
    collections = [e for e in events if e[0] == "collection"]
    assert [e[1] for e in collections] == ["000", "001", "002"]
    assert all(json.loads(e[3]) == e[2] for e in collections)
    assert {e[1] for e in events if e[0] == "section"} == {"_metadata", "calibration_config", "sensors", "patterns"}
    with pytest.raises(DatasetError, match=r"invalid JSON at line 1, column \d+: .*truncated"):
        list(split_dataset(text[:len(text) // 2], "f"))


def test_a_small_dataset_is_compacted_at_every_save(tmp_path):
    store = DatasetStore(str(tmp_path), {}, SENSORS, compact_below=2 ** 20)
    add(store)
    add(store, seed=1)
    store.delete_collection("000")
    plain = json.loads((tmp_path / "dataset.json").read_text())  # ATOM's json.load: complete at once
    assert sorted(plain["collections"]) == ["001"] and not store.dirty()
    big = DatasetStore(str(tmp_path / "big"), {}, SENSORS, compact_below=100)  # past the size: journal only
    add(big)
    assert json.loads((tmp_path / "big" / "dataset.json").read_text())["collections"] == {}


def test_split_through_a_small_window_matches_the_whole_text(tmp_path, monkeypatch):
    import io
    from atom_rviz_calibration.dataset import split
    write_dataset(str(tmp_path), 4)
    text = (tmp_path / "dataset.json").read_text()
    whole = list(split_dataset(text, "f"))
    monkeypatch.setattr(split, "CHUNK", 7)  # values, keys and numbers cut by every window edge
    assert list(split_dataset(io.StringIO(text), "f")) == whole
    broken = text.replace(', "002": ', ',\n  x "002": ')
    with pytest.raises(DatasetError) as a:
        list(split_dataset(broken, "f"))
    with pytest.raises(DatasetError) as b:
        list(split_dataset(io.StringIO(broken), "f"))
    assert str(a.value) == str(b.value) and "line 2, column 3" in str(a.value)


def test_view_parses_only_the_asked_collections_and_config_updates_are_saved(tmp_path):
    store = DatasetStore(str(tmp_path), {"world_link": "world"}, SENSORS)
    add(store)
    add(store, seed=1)
    v = store.view(["001"])
    assert v["collections"]["000"] == {} and v["collections"]["001"]["data"]["cam"]["data_file"] == "cam_001.png"
    assert v["sensors"] == json.loads(json.dumps(SENSORS))
    store.update_config({"world_link": "base"})
    add(store, seed=2)
    store.close(compact=False)
    assert load_dataset(str(tmp_path))["calibration_config"] == {"world_link": "base"}
