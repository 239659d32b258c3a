"""Labelling at real sensor sizes gives what a full-resolution search gives.

- 1920x1080 images are searched downscaled, then refined at full resolution: the corners equal
  those of the full-resolution search within 0.01 px and lie within 0.25 px of the exact
  projections (renderer bias ~0.15 px at 2x supersampling, 2 grey levels of noise); a frame
  without a board is "not detected" with the reason (a full-resolution search of such a frame
  can take minutes).
- The white level of the ChArUco refinement (a histogram of the board's bounding box) equals
  numpy's 95th percentile of the board's pixels.
- The LiDAR board component (cells, breadth first) is the connected component of the graph of
  all pairs within the link (scipy), on random clusters and on a 128-ring sweep, where the
  board's points have precision and recall >= 0.95 against the ray caster's truth.
"""
import cv2
import numpy as np
import pytest
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from atom_rviz_calibration.collect.labelling import camera, detect_corners, label_cloud, lidar3d
from atom_rviz_calibration.testing import sizes


def _arrays(res):
    return (np.array([p["id"] for p in res["idxs"]]),
            np.array([[p["x"], p["y"]] for p in res["idxs"]]).reshape(-1, 2))


@pytest.fixture(scope="module", params=["chessboard", "charuco"])
def hd(request):
    src = sizes.CameraSource(1920, 1080, request.param)
    return src, [src.frame(k, rng=np.random.default_rng(k)) for k in (0, 1)]


def test_downscaled_search_gives_the_full_resolution_corners(hd, monkeypatch):
    src, frames = hd
    for img, uv, inside in frames:
        fast = detect_corners(img, src.pattern, src.K, src.D)
        with monkeypatch.context() as m:
            m.setattr(camera, "SEARCH_SIZE", 10 ** 6)  # the full-resolution search
            full = detect_corners(img, src.pattern, src.K, src.D)
        assert fast["detected"] and full["detected"]
        ids_f, xy_f = _arrays(fast)
        ids_r, xy_r = _arrays(full)
        np.testing.assert_array_equal(ids_f, ids_r)
        assert len(ids_f) == inside.sum() == src.pattern.nx * src.pattern.ny
        assert np.abs(xy_f - xy_r).max() < 0.01
        assert np.linalg.norm(xy_f - uv[ids_f], axis=1).max() < 0.25


def test_a_large_frame_without_a_board_is_not_detected():
    src = sizes.CameraSource(1920, 1080, "chessboard", board=False)
    img, _, inside = src.frame(0)
    assert not inside.any()
    res = detect_corners(img, src.pattern)
    assert res["detected"] is False and res["idxs"] == []
    assert res["reason"] == f"no full {src.pattern.nx}x{src.pattern.ny} chessboard found"


def test_downscaling_maps_pixel_centres():
    grey = np.zeros((2160, 3840), np.uint8)
    small, ratio = camera._downscaled(grey)
    assert small.shape == (720, 1280) and ratio == (3.0, 3.0)
    np.testing.assert_allclose(camera._upscaled([[0.0, 0.0], [1279.0, 719.0]], ratio), [[1.0, 1.0], [3838.0, 2158.0]])
    assert camera._downscaled(grey[:480, :640])[0] is not None and camera._downscaled(grey[:480, :640])[1] == (1.0, 1.0)


@pytest.mark.parametrize("seed", range(6))
def test_white_level_is_the_95th_percentile_of_the_outline(seed):
    rng = np.random.default_rng(seed)
    h, w = 300, 400
    grey = rng.integers(0, 256, (h, w)).astype(np.uint8)
    centre = rng.uniform([-50, -50], [w + 50, h + 50])  # sometimes partly outside the image
    ang = np.sort(rng.uniform(0, 2 * np.pi, 6))
    outline = centre + np.column_stack([np.cos(ang), np.sin(ang)]) * rng.uniform(30, 150)
    o16 = np.round(outline * 16).astype(np.int32)
    mask = np.zeros_like(grey)
    cv2.fillConvexPoly(mask, o16, 255, cv2.LINE_8, 4)
    want = float(np.percentile(grey[mask > 0], 95)) if np.any(mask) else 255.0
    assert camera._white_level(grey, o16) == pytest.approx(want, abs=1e-9)


def reference_component(points, start, link):
    """The connected component of ``start`` in the graph of every pair within ``link`` (scipy)."""
    pairs = cKDTree(points).query_pairs(link, output_type="ndarray")
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(len(points),) * 2)
    _, comp = connected_components(graph, directed=False)
    return np.flatnonzero(comp == comp[start])


@pytest.mark.parametrize("seed", range(8))
def test_connected_to_is_the_connected_component(seed):
    """Clusters whose gaps straddle the link distance (chains of points, blobs, lone points)."""
    rng = np.random.default_rng(seed)
    parts = [rng.normal(c, s, (n, 3)) for c, s, n in zip(rng.uniform(-1, 1, (6, 3)), rng.uniform(0.02, 0.2, 6),
                                                        rng.integers(1, 400, 6))]
    t = np.linspace(0, 1, 60)[:, None]
    parts.append(rng.uniform(-1, 1, 3) + t * rng.uniform(-1, 1, 3))  # a chain with ~2-3 cm steps
    points = np.concatenate(parts)
    link = float(rng.uniform(0.02, 0.15))
    for start in rng.integers(0, len(points), 5):
        np.testing.assert_array_equal(lidar3d.connected_to(points, int(start), link),
                                      reference_component(points, int(start), link))


def test_128_ring_board_is_found_as_with_the_pair_graph(monkeypatch):
    src = sizes.LidarSource()
    cloud, on = src.sweep(np.random.default_rng(0))
    assert len(cloud) == 128 * 2048
    pts = np.column_stack([cloud[k] for k in "xyz"]).astype(float)
    seed = src.centre + [0.05, -0.05, 0.03]
    res = label_cloud(pts, cloud["ring"], seed, src.pattern)
    got, truth = set(res["idxs"]), set(np.flatnonzero(on))
    tp = len(got & truth)
    assert res["detected"] and tp / len(got) >= 0.95 and tp / len(truth) >= 0.95
    monkeypatch.setattr(lidar3d, "connected_to", reference_component)
    assert label_cloud(pts, cloud["ring"], seed, src.pattern) == res
