"""Chessboard orientation: rendered boards with full and partial (cut) outer squares, turned every
way, get the ids of geometry.Pattern; a symmetric board is declared ambiguous; OpenCV's sample
stereo photographs are labelled alike in both cameras of every pair; the labelled image shows ids,
the origin and the axes.

Tolerances: every corner within 0.5 px of its id's exact projection (2 grey levels of noise), with
outer squares cut down to a third of a square; a wrong id would be a square (>= 25 px) away.
"""
import os

import cv2
import numpy as np
import pytest

from atom_rviz_calibration.collect.labelling import detect_corners
from atom_rviz_calibration.collect.labelling.camera import chessboard_orientation
from atom_rviz_calibration.collect.labelling.drawing import board_axes, draw_detection
from atom_rviz_calibration.geometry import Pattern

PHOTOS = os.path.join(os.path.dirname(__file__), "..", "data", "opencv_stereo")
PAIRS = [1, 2, 3, 4, 5, 6, 7, 8, 9, 11, 12, 13, 14]


def pattern(nx, ny, size=0.025):
    return Pattern({"pattern_type": "chessboard", "dimension": {"x": nx, "y": ny}, "size": size,
                    "border_size": size}, "pattern_1")


def render(nx, ny, outer=1.0, angle=0.0, tilt=0.0, sq=40, seed=0):
    """A chessboard (square (0, 0) black) whose outer squares are cut to ``outer`` of a square,
    on a grey frame, warped into a 640x480 image turned ``angle`` degrees, tilted ``tilt``.

    Returns the image (480, 640) uint8 and the exact pixel of every inner corner, (nx * ny, 2),
    row ``iy * nx + ix``.
    """
    sx, sy = (nx + 1) * sq, (ny + 1) * sq
    iy, ix = np.mgrid[0:sy, 0:sx] // sq
    tex = np.where((ix + iy) % 2 == 0, 20, 235).astype(np.uint8)
    cut = int(round((1.0 - outer) * sq))
    tex = tex[cut:sy - cut, cut:sx - cut]
    pad = 25
    tex = cv2.copyMakeBorder(tex, pad, pad, pad, pad, cv2.BORDER_CONSTANT, value=160)  # the board's frame
    off = pad - cut  # texture edge coordinate of the uncut board's corner
    h, w = tex.shape
    a, t = np.deg2rad(angle), np.deg2rad(tilt)
    # centre, tilt (perspective about the vertical axis), rotate; then scale into 85 % of the image
    C = np.array([[1, 0, -w / 2], [0, 1, -h / 2], [0, 0, 1.0]])
    P = np.array([[1, 0, 0], [0, 1, 0], [np.sin(t) / w, 0, 1.0]])
    R = np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1.0]])
    box = np.array([[0, 0, 1], [w, 0, 1], [w, h, 1], [0, h, 1.0]]) @ (R @ P @ C).T
    box = box[:, :2] / box[:, 2:]
    lo, hi = box.min(axis=0), box.max(axis=0)
    scale = 0.85 * min(640 / (hi[0] - lo[0]), 480 / (hi[1] - lo[1]))
    S = np.array([[scale, 0, -scale * (lo[0] + hi[0]) / 2], [0, scale, -scale * (lo[1] + hi[1]) / 2], [0, 0, 1.0]])
    T = np.array([[1, 0, 320], [0, 1, 240], [0, 0, 1.0]])
    H = T @ S @ R @ P @ C
    rng = np.random.default_rng(seed)
    bg = rng.integers(40, 90, size=(480, 640)).astype(np.uint8)
    warped = cv2.warpPerspective(tex, H, (640, 480), flags=cv2.INTER_LINEAR)
    mask = cv2.warpPerspective(np.full_like(tex, 255), H, (640, 480), flags=cv2.INTER_NEAREST)
    img = np.where(mask > 0, warped, bg)
    img = np.clip(img + rng.normal(0, 2.0, img.shape), 0, 255).astype(np.uint8)
    cy, cx = np.divmod(np.arange(nx * ny), nx)
    edge = np.column_stack([(cx + 1) * sq + off, (cy + 1) * sq + off]).astype(float)
    pc = np.column_stack([edge - 0.5, np.ones(len(edge))]) @ H.T  # pixel-centre coordinates
    return img, pc[:, :2] / pc[:, 2:]


def id_errors(res, exact):
    ids = np.array([p["id"] for p in res["idxs"]])
    xy = np.array([[p["x"], p["y"]] for p in res["idxs"]])
    return np.linalg.norm(xy - exact[ids], axis=1)


@pytest.mark.parametrize("nx,ny", [(9, 6), (11, 8)])
@pytest.mark.parametrize("outer", [1.0, 0.5, 0.35])
@pytest.mark.parametrize("angle,tilt", [(0, 0), (180, 0), (90, 20), (270, -25), (165, 30), (15, -30)])
def test_rendered_boards_get_pattern_ids_for_full_and_cut_outer_squares(nx, ny, outer, angle, tilt):
    img, exact = render(nx, ny, outer, angle, tilt)
    res = detect_corners(img, pattern(nx, ny))
    assert res["detected"], res.get("reason")
    assert len(res["idxs"]) == nx * ny
    e = id_errors(res, exact)
    assert e.max() < 0.5, (e.max(), res["idxs"][0])
    assert res["orientation_agreement"] >= 0.95


def test_a_symmetric_board_is_declared_ambiguous_not_guessed():
    img, _ = render(8, 6, 0.5, 30, 10)
    res = detect_corners(img, pattern(8, 6))
    assert res == {"detected": False, "idxs": [], "orientation_agreement": 0.5,
                   "reason": res["reason"]}
    assert "looks the same turned by 180 degrees" in res["reason"]


def test_unclear_square_colours_are_declared_ambiguous():
    img, exact = render(9, 6, 1.0, 0, 0)
    grid = exact.reshape(6, 9, 2)
    turn, agreement, contrast, reason = chessboard_orientation(img, grid)
    assert turn is False and agreement == 1.0 and contrast > 150 and reason == ""
    flat = np.full_like(img, 128)  # no colours at all: neither orientation fits
    turn, agreement, contrast, reason = chessboard_orientation(flat, grid)
    assert turn is None and "ambiguous" in reason
    assert chessboard_orientation(img, grid[::-1, ::-1])[0] is True  # labelled the other way round


def photo(side, k):
    img = cv2.imread(os.path.join(PHOTOS, f"{side}{k:02d}.jpg"), cv2.IMREAD_GRAYSCALE)
    assert img is not None and img.shape == (480, 640)
    return img


def test_every_sample_stereo_photograph_is_labelled_alike_in_both_cameras():
    """In each pair the same id is the same physical corner: the rig is side by side, so a corner's
    row differs little between the cameras (a 180-degree slip moves it across the board)."""
    p = pattern(9, 6)
    for k in PAIRS:
        res = {side: detect_corners(photo(side, k), p) for side in ("left", "right")}
        for side, r in res.items():
            assert r["detected"], (side, k, r.get("reason"))
            assert r["orientation_agreement"] >= 0.95, (side, k)
        yl = np.array([q["y"] for q in res["left"]["idxs"]])
        yr = np.array([q["y"] for q in res["right"]["idxs"]])
        same, slipped = np.median(np.abs(yl - yr)), np.median(np.abs(yl - yr[::-1]))
        assert same < 30 and slipped > 60, (k, same, slipped)


def test_labelled_image_shows_ids_origin_and_axes():
    p = pattern(9, 6)
    img, exact = render(9, 6, 0.5, 20, 0)
    res = detect_corners(img, p)
    out = draw_detection(img, res, p)
    assert out.shape == (480, 640, 3) and out.dtype == np.uint8
    o = exact[0].round().astype(int)
    ring = out[o[1] - 25:o[1] + 25, o[0] - 25:o[0] + 25]
    assert np.any((ring[..., 0] > 200) & (ring[..., 2] < 60)), "no origin ring (blue) at corner 0"
    axes = board_axes(p, res["idxs"])
    np.testing.assert_allclose(axes[0], exact[0], atol=0.5)
    np.testing.assert_allclose(axes[1], exact[3], atol=0.5)   # 3 squares along x: corner (3, 0)
    np.testing.assert_allclose(axes[2], exact[27], atol=0.5)  # 3 squares along y: corner (0, 3)
    mid_x = ((axes[0] + axes[1]) / 2).round().astype(int)
    patch = out[mid_x[1] - 3:mid_x[1] + 4, mid_x[0] - 3:mid_x[0] + 4]
    assert np.any((patch[..., 2] > 200) & (patch[..., 1] < 60)), "no red x axis"
    yellow = (out[..., 0] < 60) & (out[..., 1] > 200) & (out[..., 2] > 200)
    assert yellow.sum() > 54 * 5, "corner ids not written"
    none = draw_detection(img, {"detected": False, "idxs": []}, p, "no full 9x6 chessboard found")
    assert np.count_nonzero((none[..., 2] > 200) & (none[..., 1] < 60)) > 200
