"""The save guard: per-sensor stamped buffers, matching by stamp, stillness, freshness, readiness,
the bounded (wall-clock) wait for labels and auto-save periods.

Scenes are the demo's first stop labelled once, then copied with new stamps and moved corners /
board centres. Tolerances are the defaults (1 px, 0.01 m per frame over 0.5 s) unless stated.
"""
import copy
import os
import threading
import time

import numpy as np
import pytest

from atom_rviz_calibration import collect as col
from atom_rviz_calibration.collect.buffer import Frame
from atom_rviz_calibration.dataset import load_dataset

from test_collector import SENSORS, STOPS, make_collector, nominal_lookup, observations


@pytest.fixture(scope="module")
def base(tmp_path_factory):
    """One labelled item per demo sensor at stop 0 (stamp 100)."""
    c = make_collector(tmp_path_factory.mktemp("base"))
    from test_collector import SIM
    out = {}
    for s, obs in observations(STOPS[0]).items():
        if s in c.seeds:
            c.set_seed(s, SIM.board_centre(s, STOPS[0].joints, STOPS[0].T_world_pattern))
        out[s] = c.label(obs)
        assert out[s].labels["pattern_1"]["detected"], s
    return out


def clone(item, stamp, shift=0.0, detected=True):
    """``item`` re-stamped; corners moved ``shift`` px in x (cameras) or the centre ``shift`` m (LiDARs)."""
    header = dict(item.obs.header, stamp={"secs": int(stamp), "nsecs": int(round((stamp % 1) * 1e9))})
    obs = col.Observation(item.obs.sensor, stamp, header, item.obs.payload)
    labels, extra = copy.deepcopy(item.labels), dict(item.extra)
    lab = labels["pattern_1"]
    if not detected:
        lab.update(detected=False, idxs=[])
        extra.pop("centre", None)
    elif "centre" in extra:
        extra["centre"] = np.asarray(extra["centre"]) + [shift, 0.0, 0.0]
    else:
        for p in lab["idxs"]:
            p["x"] += shift
    return col.Labelled(obs, labels, extra)


def feed(c, base, stamps, shifts=None, sensors=None, detected=True):
    for k, t in enumerate(stamps):
        for s in sensors or SENSORS:
            shift = (shifts or {}).get(s, [0.0] * len(stamps))[k]
            c.update(clone(base[s], t, shift, detected and base[s].labels["pattern_1"]["detected"]))


def test_match_takes_the_smallest_spread_and_the_newest_of_ties():
    f = lambda s, t: Frame(s, t)  # noqa: E731
    cands = {"a": [f("a", 1.0), f("a", 2.0), f("a", 3.0)], "b": [f("b", 1.05), f("b", 1.98), f("b", 3.04)]}
    chosen, spread = col.match(cands, 0.5)
    assert (chosen["a"].stamp, chosen["b"].stamp) == (2.0, 1.98) and spread == pytest.approx(0.02)
    same = {"a": [f("a", 1.0), f("a", 2.0)], "b": [f("b", 1.0), f("b", 2.0)]}
    assert col.match(same, 0.1)[0]["b"].stamp == 2.0  # tie: the newest
    chosen, spread = col.match({"a": [f("a", 1.0)], "b": [f("b", 1.7)]}, 0.5)
    assert chosen is None and spread == pytest.approx(0.7)
    assert col.match({"a": [f("a", 1.0)], "b": [f("b", 9.0)]}, 0)[0] is not None  # 0: no limit


def test_buffer_is_bounded_in_frames_and_span_and_a_time_jump_clears_it():
    buf = col.FrameBuffer(["a", "b"], max_frames=5, max_span=0.35)
    for k in range(100):
        buf.add(Frame("a", 10 + 0.1 * k, raw=bytearray(10)))
    frames = buf.snapshot()["a"]
    assert len(frames) <= 5 and frames[-1].stamp - frames[0].stamp <= 0.35 + 1e-9
    assert frames[-1].stamp == pytest.approx(19.9)
    buf.add(Frame("a", 19.85))  # out of order: kept in stamp order
    assert [f.stamp for f in buf.snapshot()["a"]] == sorted(f.stamp for f in buf.snapshot()["a"])
    buf.add(Frame("b", 19.9))
    buf.add(Frame("a", 3.0))  # the bag started over
    assert [f.stamp for f in buf.snapshot()["a"]] == [3.0] and buf.snapshot()["b"] == []


def test_judge_still_moving_unknown(base):
    cam = base["hand_camera"]
    items = [clone(cam, t) for t in (1.0, 1.1, 1.2)]
    assert col.judge(items, 0.7).state == "still"
    moved = items + [clone(cam, 1.3, shift=2.5)]
    st = col.judge(moved, 0.8)
    assert st.state == "moving" and st.moved == pytest.approx(2.5) and st.units == "px" and st.since == 1.3
    assert "corners moved 2.5 px" in st.describe(1.0)
    assert col.judge(moved + [clone(cam, t, 2.5) for t in (1.4, 1.5, 1.6, 1.7, 1.8, 1.9)], 1.4).state == "still"
    assert col.judge(items[:1], 0.5).state == "unknown"
    assert col.judge([clone(cam, 1.0, detected=False)], 0.5).state == "undetected"
    lid = base["lidar3d"]
    st = col.judge([clone(lid, 1.0), clone(lid, 1.1, 0.004), clone(lid, 1.2, 0.03)], 0.7)
    assert st.state == "moving" and st.units == "m" and st.moved == pytest.approx(0.026)


def test_a_moving_scene_is_refused_with_the_reason(tmp_path, base):
    c = make_collector(tmp_path)
    stamps = [99.6, 99.8, 100.0]
    feed(c, base, stamps, {"hand_camera": [0, 0, 3.0], "lidar3d": [0, 0.05, 0.05]})
    ok, msg = c.save(nominal_lookup(STOPS[0].joints), {})
    assert not ok
    assert "hand_camera: moving (corners moved 3.0 px between frames, more than 1 px)" in msg
    assert "lidar3d: moving (board centre moved 0.050 m between frames, more than 0.01 m)" in msg
    assert "world_camera" not in msg and len(c.store) == 0
    r = col.readiness_fields(c.plan(), SENSORS, False)
    assert r["sensors"] == list(SENSORS) and not r["ready"]
    assert dict(zip(r["sensors"], r["still"])) == {s: s not in ("hand_camera", "lidar3d") for s in SENSORS}
    assert r["detected"] == [True] * len(SENSORS) and r["fresh"] == [True] * len(SENSORS)
    assert r["reasons"][0].startswith("moving (corners moved 3.0 px") and r["reasons"][1] == ""
    assert r["message"].startswith("not ready: hand_camera: moving")


def test_a_scene_that_just_stopped_is_saved_after_the_still_window(tmp_path, base):
    c = make_collector(tmp_path)
    moving = [99.0, 99.1, 99.2]
    feed(c, base, moving, {s: [0.0, 5.0, 10.0] if "camera" in s else [0, 0.05, 0.1] for s in SENSORS})
    still = [99.3, 99.4, 99.5]
    feed(c, base, still, {s: [12.0] * 3 if "camera" in s else [0.12] * 3 for s in SENSORS})
    ok, msg = c.save(nominal_lookup(STOPS[0].joints), {})
    assert not ok and "moving" in msg, msg  # the window (0.5 s) still holds the last move
    more = [99.6, 99.7, 99.8, 99.9]
    feed(c, base, more, {s: [12.0] * 4 if "camera" in s else [0.12] * 4 for s in SENSORS})
    ok, msg = c.save(nominal_lookup(STOPS[0].joints), {})
    assert ok, msg
    assert msg.startswith("saved collection 000 at t = 99.900 s (")


def test_a_stale_sensor_is_refused_and_not_fresh(tmp_path, base):
    c = make_collector(tmp_path)
    feed(c, base, [99.6, 99.8, 100.0], sensors=[s for s in SENSORS if s != "lidar2d"])
    feed(c, base, [99.0, 99.2], sensors=["lidar2d"])
    ok, msg = c.save(nominal_lookup({}), {})
    assert not ok and "lidar2d message 0.80 s older than hand_camera (max_duration_between_msgs = 0.5 s)" in msg
    r = col.readiness_fields(c.plan(), SENSORS, True)
    assert dict(zip(r["sensors"], r["fresh"])) == {s: s != "lidar2d" for s in SENSORS} and r["auto_save"] is True
    assert r["reasons"][r["sensors"].index("lidar2d")] == "newest message 0.80 s older than hand_camera's"


def test_not_detected_sensors_do_not_veto_but_nothing_detected_does(tmp_path, base):
    c = make_collector(tmp_path)
    feed(c, base, [99.6, 99.8, 100.0], sensors=[s for s in SENSORS if s != "lidar2d"])
    feed(c, base, [99.6, 99.8, 100.0], sensors=["lidar2d"], detected=False)
    p = c.plan()
    assert p.ready and p.message() == "ready to save (lidar2d: pattern not detected)"
    c2 = make_collector(tmp_path / "none")
    feed(c2, base, [99.6, 99.8, 100.0], detected=False)
    ok, msg = c2.save(nominal_lookup({}), {})
    assert not ok and msg == "not saved: no sensor detects the pattern"


def test_identical_stamps_match_although_one_labelling_worker_lags(tmp_path, base):
    """A busy machine: world_camera labels 3x slower than its rate; the stamps are identical."""
    c = make_collector(tmp_path, max_duration=0.1)
    stop = threading.Event()

    def worker(s, delay):
        def convert(raw):
            time.sleep(delay)
            return raw
        while not stop.is_set():
            c.label_next(s, convert, 0.1)

    c.label = lambda obs: obs  # noqa: E731  (the raw "messages" are already labelled copies)
    threads = [threading.Thread(target=worker, args=(s, 0.25 if s == "world_camera" else 0.0), daemon=True)
               for s in SENSORS]
    for t in threads:
        t.start()
    try:
        for k in range(12):
            t = 100.0 + 0.1 * k
            for s in SENSORS:
                c.add(s, t, clone(base[s], t))
            time.sleep(0.1)
        lag = c.latest()
        assert lag["hand_camera"].stamp - lag["world_camera"].stamp >= 0.1  # behind by more than max_duration
        ok, msg = c.save(nominal_lookup(STOPS[0].joints), {})
    finally:
        stop.set()
        for t in threads:
            t.join(2)
    assert ok, msg
    stamp = float(msg.split(" at t = ")[1].split(" s")[0])
    d = load_dataset(os.path.join(tmp_path, "dataset.json"))
    for s in SENSORS:
        h = d["collections"]["000"]["data"][s]["header"]["stamp"]
        assert h["secs"] + h["nsecs"] * 1e-9 == pytest.approx(stamp, abs=1e-6), s


def test_the_wait_for_labels_is_bounded_on_the_wall_clock(tmp_path, base):
    c = make_collector(tmp_path)
    c.label_wait = 0.3
    feed(c, base, [99.8, 99.9])
    for s in SENSORS:  # newer messages nobody labels (no worker, as when labelling is stuck)
        c.add(s, 100.0, raw=clone(base[s], 100.0))
    tic = time.monotonic()
    ok, msg = c.save(nominal_lookup({}), {})
    assert time.monotonic() - tic < 1.5
    assert not ok and "hand_camera: its message at t = 100.000 s was not labelled within 0.3 s" in msg


def test_a_save_judges_the_scene_after_the_call(tmp_path, base):
    """With wait_new the scene is judged on messages that arrive (and are labelled) after the call:
    a board that starts moving just as Save is pressed is refused; a stopped stream runs into the
    bound and is judged on what it has."""
    c = make_collector(tmp_path)
    c.label_wait = 1.0
    c.label = lambda obs: obs  # noqa: E731  (the raw "messages" are already labelled copies)
    for t in (99.6, 99.8, 100.0):
        for s in SENSORS:
            c.add(s, t, clone(base[s], t))
            c.label_next(s, lambda raw: raw, 0.1)
    assert c.plan().ready

    def stream():
        time.sleep(0.2)
        for s in SENSORS:
            c.add(s, 100.2, clone(base[s], 100.2, 4.0 if "camera" in s else 0.04))
            c.label_next(s, lambda raw: raw, 0.5)
    feeder = threading.Thread(target=stream)
    feeder.start()
    ok, msg = c.save(nominal_lookup(STOPS[0].joints), {}, wait_new=True)
    feeder.join()
    assert not ok and "hand_camera: moving (corners moved 4.0 px" in msg
    tic = time.monotonic()
    c2 = make_collector(tmp_path / "stopped")
    c2.label_wait = 0.4
    feed(c2, base, [99.6, 99.8, 100.0])
    ok, msg = c2.save(nominal_lookup(STOPS[0].joints), {}, wait_new=True)
    assert ok, msg
    assert 0.4 <= time.monotonic() - tic < 1.5


def test_auto_saver_saves_once_per_still_period():
    a = col.AutoSaver(still_time=1.0)
    fired = [a.update(t, False, True) for t in np.arange(0, 3, 0.1)]
    assert sum(fired) == 1 and 9 <= fired.index(True) <= 11
    # a detection flickering (ready on and off) while nothing moves: no second save
    assert not any(a.update(t, False, k % 2 == 0) for k, t in enumerate(np.arange(3, 6, 0.1)))
    # the scene moves, then stands still again: one more save
    a.update(6.0, True, False)
    assert sum(a.update(t, False, True) for t in np.arange(6.1, 8, 0.1)) == 1
    assert not any(a.update(t, False, False) for t in np.arange(8.2, 11, 0.1))  # never ready: never a save
    a.update(12.0, True, False)
    assert not a.update(2.0, False, True) and not a.update(2.5, False, True)  # time ran back: starts over
    assert a.update(3.1, False, True)
