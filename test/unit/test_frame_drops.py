"""Labelling never falls behind: a worker slower than its sensor labels the newest frame and counts
the older ones it overtakes as dropped (throttled when it was holding back for its throttle);
frames a save waits for are never dropped; the drop report speaks once, then once per period.

Clocks: the buffer's waits are short (<= 0.2 s) wall-clock waits; the throttle and the drop
report use fake clocks. The streaming test labels with a 60 ms sleep at 100 Hz: at most 1 in 3
frames can be labelled, and each labelled frame is within 0.5 s of the newest (labelling every
frame in turn would lag by up to 7 s).
"""
import threading
import time

import pytest

from atom_rviz_calibration import collect as col
from atom_rviz_calibration.collect.buffer import DropReport, Frame, FrameBuffer, message_rate


def fill(buf, stamps, sensor="cam"):
    return [buf.add(Frame(sensor, t, raw=t)) for t in stamps]


def label(buf, frame, seconds=0.01):
    frame.finish(item=frame.raw)
    buf.finished(frame, seconds)


def test_a_busy_worker_takes_the_newest_and_counts_the_overtaken_as_dropped():
    buf = FrameBuffer(["cam"], max_frames=20, max_span=10.0)
    fill(buf, [1.0, 1.1, 1.2, 1.3, 1.4])  # arrived while the worker was busy elsewhere
    f = buf.wait_next("cam", 0.1)
    assert f.stamp == 1.4
    label(buf, f, 0.25)
    assert buf.counts()["cam"] == {"received": 5, "labelled": 1, "dropped": 4, "throttled": 0, "label_ms": 250.0}
    fill(buf, [1.5, 1.6])
    label(buf, buf.wait_next("cam", 0.1))
    c = buf.counts()["cam"]
    assert (c["received"], c["labelled"], c["dropped"]) == (7, 2, 5)
    assert buf.wait_next("cam", 0.05) is None  # nothing new: nothing more is dropped
    assert buf.counts()["cam"]["dropped"] == 5


def test_frames_overtaken_during_a_throttle_wait_are_throttled_not_dropped():
    clock = [0.0]
    ready = lambda frame: clock[0] >= 1.0  # noqa: E731  (a fake throttle)
    buf = FrameBuffer(["cam"], max_frames=20, max_span=10.0)
    fill(buf, [1.0])
    assert buf.wait_next("cam", 0.05, ready) is None  # held back
    fill(buf, [1.1, 1.2])
    clock[0] = 1.0
    f = buf.wait_next("cam", 0.05, ready)
    assert f.stamp == 1.2
    c = buf.counts()["cam"]
    assert (c["dropped"], c["throttled"]) == (0, 2)


def test_frames_pushed_out_of_a_full_buffer_unlabelled_are_dropped():
    buf = FrameBuffer(["cam"], max_frames=3, max_span=10.0)
    fill(buf, [1.0, 1.1, 1.2, 1.3, 1.4])  # the worker never got to the first two
    assert buf.counts()["cam"]["dropped"] == 2
    label(buf, buf.wait_next("cam", 0.1))
    assert buf.counts()["cam"]["dropped"] == 4
    labelled = buf.snapshot()["cam"][-1]
    assert labelled.stamp == 1.4 and labelled.item == 1.4


def test_a_frame_a_save_waits_for_is_labelled_first_and_never_dropped():
    buf = FrameBuffer(["cam"], max_frames=20, max_span=10.0)
    old, _, _ = fill(buf, [1.0, 1.1, 1.2])
    buf.want([old])
    f = buf.wait_next("cam", 0.1)
    assert f is old  # the wanted one first, although newer ones exist
    label(buf, f)
    assert buf.wait_next("cam", 0.1).stamp == 1.2
    assert buf.counts()["cam"]["dropped"] == 1  # only 1.1 was overtaken


def test_a_slow_labeller_streamed_faster_than_it_labels_stays_on_the_newest(tmp_path):
    sensors = {"cam": {"modality": "rgb", "topic_name": "/cam"}}
    c = col.Collector(sensors, {}, 0.1, None, {}, max_frames=20, max_span=2.0)
    c.label = lambda obs: col.Labelled(obs, {})  # noqa: E731
    stop, lags = threading.Event(), []

    def convert(raw):
        time.sleep(0.06)
        return col.Observation("cam", raw, {}, {})

    def worker():
        while not stop.is_set():
            f = c.label_next("cam", convert, 0.1)
            if f is not None:
                newest = c.frames.snapshot()["cam"][-1].stamp
                lags.append(newest - f.stamp)

    t = threading.Thread(target=worker, daemon=True)
    t.start()
    try:
        t0 = time.monotonic()
        for k in range(150):  # 1.5 s at 100 Hz (stamps follow the wall clock)
            c.add("cam", t0 + 0.01 * k, t0 + 0.01 * k)
            time.sleep(max(0.0, t0 + 0.01 * (k + 1) - time.monotonic()))
        time.sleep(0.3)
    finally:
        stop.set()
        t.join(2)
    n = c.frames.counts()["cam"]
    assert n["received"] == 150
    assert 3 <= n["labelled"] <= 50 and n["dropped"] >= 100
    assert n["received"] - n["labelled"] - n["dropped"] in (0, 1)  # every frame is accounted for
    assert max(lags) < 0.5, lags  # each label is of a recent frame (labelling them all would lag by seconds)
    assert n["label_ms"] == pytest.approx(60.0, abs=40.0)


def test_the_drop_report_speaks_when_dropping_starts_then_once_per_period():
    now = [0.0]
    rep = DropReport(period=30.0, clock=lambda: now[0])
    counts = {"received": 10, "labelled": 10, "dropped": 0, "throttled": 0, "label_ms": 80.0}
    assert rep.line("cam", counts) is None  # nothing dropped
    now[0] = 5.0
    counts.update(received=40, labelled=12, dropped=28)
    line = rep.line("cam", counts, hz=30.0)
    assert line == ("cam: labelling takes 80 ms a message, its messages come at 30.0 Hz: it labels the newest "
                    "and dropped 28 older in the last 5 s (28 since the start)")
    now[0] = 20.0
    counts.update(dropped=60)
    assert rep.line("cam", counts) is None  # within the period
    now[0] = 35.0
    assert "dropped 32 older in the last 30 s (60 since the start)" in rep.line("cam", counts)
    now[0] = 70.0
    assert rep.line("cam", counts) is None  # nothing new dropped
    assert rep.line("lidar", dict(counts, dropped=3)) is not None  # every sensor has its own period


def test_message_rate_from_stamps():
    frames = [Frame("cam", t) for t in (1.0, 1.1, 1.2, 1.3, 1.6)]
    assert message_rate(frames) == pytest.approx(10.0)
    assert message_rate(frames[:1]) is None
