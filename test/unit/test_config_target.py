"""config_tool target / links, and save adding and removing a sensor.

The target is checked at true scale: the PDF's page is the paper it names (ISO sizes, 0.01 pt),
the board image is placed at the reported size (0.01 pt), the PNG's pHYs says the resolution it was
drawn at, and the PNG's board is detected back (every ChArUco corner, every chessboard corner).
"""
import io
import json
import os
import re
import shutil
import struct
import zlib

import cv2
import numpy as np
import pytest

from atom_rviz_calibration import cvcompat
from atom_rviz_calibration.cli.config_tool import run
from atom_rviz_calibration.config import target as tg
from atom_rviz_calibration.config import load_config
from atom_rviz_calibration.geometry import Pattern

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CAM = {"link": "world_camera_optical_frame", "parent_link": "tripod_top", "child_link": "world_camera_link",
       "topic_name": "/cam2/image_raw", "modality": "rgb"}


@pytest.fixture
def config(tmp_path, monkeypatch):
    monkeypatch.setenv("ROS_PACKAGE_PATH", ROOT)
    path = tmp_path / "config.yml"
    shutil.copy(os.path.join(ROOT, "calibration", "config.yml"), path)
    return str(path)


def _save(path, changes):
    return run(["save", path], stdin=io.StringIO(json.dumps({"changes": changes})))


def test_paper_is_the_smallest_a_size_that_fits():
    assert tg.paper_for(150, 200)[0] == "A4 portrait"
    assert tg.paper_for(260, 150)[0] == "A4 landscape"
    assert tg.paper_for(760, 580)[0] == "A0 portrait"  # with margins too tall for A1 landscape (594 mm)
    assert tg.paper_for(1500, 1000)[0] == "larger than A0: print in pieces"


def test_png_dpi_chunk():
    data = tg.png_with_dpi(np.zeros((4, 4), np.uint8), 300)
    i = data.index(b"pHYs")
    ppm_x, ppm_y, unit = struct.unpack(">IIB", data[i + 4:i + 13])
    assert (ppm_x, ppm_y, unit) == (11811, 11811, 1)
    assert struct.unpack(">I", data[i + 13:i + 17])[0] == zlib.crc32(data[i:i + 13]) & 0xFFFFFFFF
    assert cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_GRAYSCALE).shape == (4, 4)


@pytest.mark.parametrize("kind", ["charuco", "chessboard"])
def test_target_true_scale_and_detectable(config, tmp_path, kind):
    if kind == "chessboard":
        code, _ = _save(config, {"calibration_patterns.pattern_1.pattern_type": "chessboard",
                                 "calibration_patterns.pattern_1.dimension": {"x": 9, "y": 6}})
        assert code == 0
    code, reply = run(["target", config, "--out", str(tmp_path / "t"), "--dpi", "60"])
    assert code == 0, reply
    (t,) = reply["targets"]
    pattern = Pattern(load_config(config).data["calibration_patterns"]["pattern_1"])
    w, h = tg.board_size_mm(pattern)
    assert t["width_mm"] == pytest.approx(w, abs=1.0) and t["height_mm"] == pytest.approx(h, abs=1.0)
    assert t["type"] == kind and kind in t["caption"] and f"square {pattern.size * 1000:g} mm" in t["caption"]
    pdf = open(t["pdf"], "rb").read()
    assert pdf.startswith(b"%PDF-1.4") and pdf.rstrip().endswith(b"%%EOF")
    box = [float(v) for v in re.search(rb"/MediaBox \[0 0 ([\d.]+) ([\d.]+)\]", pdf).groups()]
    name, sheet_w, sheet_h = tg.paper_for(w, h)
    assert t["paper"] == name
    assert box == pytest.approx([sheet_w * tg.PT_PER_MM, sheet_h * tg.PT_PER_MM], abs=0.01)
    cm = [float(v) for v in re.search(rb"q ([\d.]+) 0 0 ([\d.]+) [\d.]+ [\d.]+ cm /Im1 Do", pdf).groups()]
    assert cm == pytest.approx([t["width_mm"] * tg.PT_PER_MM, t["height_mm"] * tg.PT_PER_MM], abs=0.01)
    png = cv2.imread(t["png"], cv2.IMREAD_GRAYSCALE)
    board = png[:int(round(t["height_mm"] * t["dpi"] / 25.4))]
    if kind == "charuco":
        ids, pts = cvcompat.detect_charuco(board, pattern)
        assert sorted(np.asarray(ids).tolist()) == list(range(pattern.n_corners))
        # corner 0 sits one square (plus the white border beyond it) in from the top-left edge
        ppmm = t["dpi"] / 25.4
        first = pts[list(ids).index(0)]
        expect = (pattern.border[0] * 1000 * ppmm, pattern.border[1] * 1000 * ppmm)
        assert first == pytest.approx(expect, abs=2.0)
    else:
        ok, corners = cv2.findChessboardCorners(board, (pattern.nx, pattern.ny))
        assert ok and len(corners) == pattern.n_corners


def test_target_of_a_bad_pattern_names_it(config, tmp_path):
    assert _save(config, {"calibration_patterns.pattern_1.size": 0.06})[0] == 0
    cfg = open(config).read().replace("size: 0.06", "size: -1", 1)
    open(config, "w").write(cfg)
    code, reply = run(["target", config, "--out", str(tmp_path)])
    assert code == 2 and "calibration_patterns.pattern_1" in reply["error"], reply
    code, reply = run(["target", config, "--dpi", "5"])
    assert code == 2


def test_links_lists_the_description(config):
    code, reply = run(["links", config])
    assert code == 0, reply
    assert "tripod_top" in reply["links"] and "world_camera_optical_frame" in reply["links"]
    j = {x["name"]: x for x in reply["joints"]}
    cam = next(x for x in j.values() if x["child"] == "world_camera_link")
    assert cam["parent"] == "tripod_top" and cam["type"] in ("fixed", "floating")


def test_save_adds_a_sensor_validated(config):
    code, reply = _save(config, {"sensors.cam2": CAM})
    assert code == 0, reply
    assert reply["config"]["sensors"]["cam2"]["topic_name"] == "/cam2/image_raw"
    assert "cam2" in load_config(config).data["sensors"]
    before = open(config).read()
    bad = dict(CAM, parent_link="no_such_link")
    del bad["topic_name"]
    code, reply = _save(config, {"sensors.cam3": bad})
    assert code == 1
    keys = {p["key"] for p in reply["problems"]}
    assert "sensors.cam3.topic_name" in keys and any(k.startswith("sensors.cam3.parent_link") for k in keys), keys
    assert open(config).read() == before  # nothing written


def test_save_removes_a_sensor_and_keeps_the_rest(config):
    text = open(config).read()
    code, reply = _save(config, {"sensors.lidar2d": None})
    assert code == 0, reply
    assert "lidar2d" not in reply["config"]["sensors"] and "lidar3d" in reply["config"]["sensors"]
    after = open(config).read()
    assert "lidar2d:" not in after.split("sensors:")[1].split("calibration_patterns")[0]
    assert [l for l in text.splitlines() if l.lstrip().startswith("#")][:5] == \
        [l for l in after.splitlines() if l.lstrip().startswith("#")][:5]  # comments kept
    code, reply = _save(config, {"sensors.ghost": None})
    assert code == 1 and "there is no 'ghost' in sensors to remove" in reply["error"]


def test_removing_the_anchored_sensor_is_refused(config):
    assert _save(config, {"anchored_sensor": "world_camera"})[0] == 0
    code, reply = _save(config, {"sensors.world_camera": None})
    assert code == 1 and "anchored_sensor" in {p["key"] for p in reply["problems"]}, reply
