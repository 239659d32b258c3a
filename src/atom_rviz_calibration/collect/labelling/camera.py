"""Corner detection in camera images: chessboard and ChArUco, with sub-pixel refinement.

Corner ids follow geometry.Pattern: ``id = iy * nx + ix`` at ``(ix * size, iy * size, 0)`` in the
pattern frame, x along ``dimension.x``. Rejection rules:

- chessboard: the full ``nx x ny`` grid must be found (``findChessboardCorners``), else
  ``detected: False``. The 180-degree ambiguity of the grid is resolved with the square colours
  (the square diagonally outside corner 0 is black, as printed by the demo and by OpenCV's
  ChArUco boards) and the handedness (a camera sees the printed face with x to the right of y).
- ChArUco: at least :data:`MIN_CHARUCO_CORNERS` interpolated corners whose sub-pixel window
  lies inside the image (corners closer to the image border than the window are dropped: their
  refinement is clipped and biased), else ``detected: False``.

The ArUco / ChArUco calls go through :mod:`atom_rviz_calibration.cvcompat` (every OpenCV version
labels the same board alike). Pure Python; never imports rospy.
"""
import cv2
import numpy as np

from ...cvcompat import aruco_dictionary, charuco_board, detect_charuco  # noqa: F401 (collect.labelling exports the first two)
from ...errors import LabellingError

MIN_CHARUCO_CORNERS = 6
_SUBPIX = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 50, 0.001)


def _grey(image):
    image = np.asarray(image)
    if image.ndim == 3 and image.shape[2] == 3:
        return cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
    if image.ndim == 3 and image.shape[2] == 4:
        return cv2.cvtColor(image, cv2.COLOR_BGRA2GRAY)
    if image.ndim != 2:
        raise LabellingError(f"image: expected (h, w) or (h, w, 3), got shape {image.shape}")
    return image.astype(np.uint8)


def _refine(grey, pts, local, factor):
    """cornerSubPix per corner with a window half-size of ``factor`` x its shortest distance to a
    neighbouring corner (``local``, (n,) px; oblique views shrink one direction), grouped by
    window size. Returns the refined points (n, 2) and the half-sizes (n,)."""
    halves = np.clip((factor * np.asarray(local)).astype(int), 2, 12)
    ref = np.asarray(pts, dtype=np.float32).copy()
    for half in np.unique(halves):
        sel = halves == half
        ref[sel] = cv2.cornerSubPix(grey, np.ascontiguousarray(ref[sel]).reshape(-1, 1, 2), (int(half), int(half)),
                                    (-1, -1), _SUBPIX).reshape(-1, 2)
    return ref, halves


def _result(ids, pts):
    order = np.argsort(ids)
    return {"detected": True, "idxs": [{"id": int(ids[i]), "x": float(pts[i, 0]), "y": float(pts[i, 1])}
                                       for i in order]}


def _canonical_chessboard(grey, pts, nx, ny):
    """Reorder a full grid (n, 2) so that row-major ids match geometry.Pattern (see module docstring)."""
    grid = pts.reshape(ny, nx, 2)
    ex, ey = grid[0, 1] - grid[0, 0], grid[1, 0] - grid[0, 0]
    if ex[0] * ey[1] - ex[1] * ey[0] < 0:  # mirrored labelling: flip the rows
        grid = grid[::-1]
        ex, ey = grid[0, 1] - grid[0, 0], grid[1, 0] - grid[0, 0]

    def darkness(corner, dx, dy):
        p = corner - 0.5 * (dx + dy)
        x, y = int(round(p[0])), int(round(p[1]))
        if 0 <= x < grey.shape[1] and 0 <= y < grey.shape[0]:
            return float(grey[y, x])
        return 128.0

    first = darkness(grid[0, 0], ex, ey)
    last = darkness(grid[-1, -1], grid[-1, -2] - grid[-1, -1], grid[-2, -1] - grid[-1, -1])
    if first > last + 20.0:  # the black outer square is at the other end: rotate by 180 degrees
        grid = grid[::-1, ::-1]
    return grid.reshape(-1, 2)


def detect_corners(image, pattern, K=None, D=None):
    """Find the pattern's corners in an image.

    Parameters
    ----------
    image : ndarray, shape (h, w) or (h, w, 3) bgr, uint8
    pattern : atom_rviz_calibration.geometry.patterns.Pattern
    K : ndarray, shape (3, 3), optional
        Camera matrix (ChArUco interpolation uses it when given).
    D : ndarray, shape (k,), optional
        Distortion coefficients.

    Returns
    -------
    dict
        ``detected`` (bool) and ``idxs``: ``[{"id": int, "x": float, "y": float}]`` in pixels,
        sorted by id (empty when not detected).
    """
    grey = _grey(image)
    none = {"detected": False, "idxs": []}
    nx, ny = pattern.nx, pattern.ny
    if pattern.type == "chessboard":
        flags = cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE
        found, pts = cv2.findChessboardCorners(grey, (nx, ny), flags=flags)
        if not found or pts is None or len(pts) != nx * ny:
            return none
        grid = pts.reshape(ny, nx, 2).astype(float)
        local = np.full((ny, nx), np.inf)
        dx = np.linalg.norm(np.diff(grid, axis=1), axis=2)  # (ny, nx - 1)
        dy = np.linalg.norm(np.diff(grid, axis=0), axis=2)  # (ny - 1, nx)
        local[:, :-1] = np.minimum(local[:, :-1], dx)
        local[:, 1:] = np.minimum(local[:, 1:], dx)
        local[:-1, :] = np.minimum(local[:-1, :], dy)
        local[1:, :] = np.minimum(local[1:, :], dy)
        pts, _ = _refine(grey, grid.reshape(-1, 2), local.ravel(), 0.4)
        pts = _canonical_chessboard(grey, pts, nx, ny)
        return _result(np.arange(nx * ny), pts)
    if pattern.type != "charuco":
        raise LabellingError(f"pattern {pattern.name}: pattern_type {pattern.type!r} is not chessboard or charuco")
    ch_ids, ch_pts = detect_charuco(grey, pattern, K, D)
    if len(ch_ids) < MIN_CHARUCO_CORNERS:
        return none
    keep = (ch_ids >= 0) & (ch_ids < nx * ny)
    ch_ids, ch_pts = ch_ids[keep], ch_pts[keep]
    if len(ch_ids) < MIN_CHARUCO_CORNERS:
        return none
    ch_pts, half = _refine_charuco(grey, pattern, ch_ids, ch_pts)  # half: (n,) window half-sizes
    h, w = grey.shape
    inside = ((ch_pts[:, 0] >= half) & (ch_pts[:, 0] <= w - 1 - half) & (ch_pts[:, 1] >= half)
              & (ch_pts[:, 1] <= h - 1 - half))
    if np.count_nonzero(inside) < MIN_CHARUCO_CORNERS:
        return none
    return _result(ch_ids[inside], ch_pts[inside])


def _marker_quads(pattern, grow):
    """The ChArUco markers' squares in the pattern frame, grown by ``grow`` m: (m, 4, 2)."""
    s = pattern.size
    m = (s - float(pattern.inner_size or 0.75 * s)) / 2.0 - grow
    quads = []
    for j in range(pattern.ny + 1):
        for i in range(pattern.nx + 1):
            if (i + j) % 2 == 1:  # white squares carry the markers (square (0, 0) is black)
                x0, y0 = (i - 1) * s + m, (j - 1) * s + m
                x1, y1 = i * s - m, j * s - m
                quads.append([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])
    return np.array(quads)


def _refine_charuco(grey, pattern, ids, pts):
    """cornerSubPix on a copy of the image whose markers are painted white.

    The marker edges sit only ``(size - inner_size) / 2`` from each corner, which biases a
    sub-pixel window large enough to be precise. The markers' outlines are mapped into the image
    with the homography of the interpolated corners (a local approximation under distortion,
    hence a margin of a quarter of the gap) and filled with the board's white level, so the
    window sees a plain chessboard corner.
    """
    obj = pattern.corners[ids, :2]
    H, _ = cv2.findHomography(obj, pts, 0)
    if H is None:
        return pts, np.full(len(pts), 2)
    gap = (pattern.size - float(pattern.inner_size or 0.75 * pattern.size)) / 2.0
    quads = _marker_quads(pattern, grow=0.25 * gap)
    img_q = cv2.perspectiveTransform(quads.reshape(-1, 1, 2), H).reshape(-1, 4, 2)
    outline = cv2.perspectiveTransform(pattern.outline[:, :2].reshape(-1, 1, 2), H).reshape(-1, 2)
    mask = np.zeros_like(grey)
    cv2.fillConvexPoly(mask, np.round(outline * 16).astype(np.int32), 255, cv2.LINE_8, 4)
    white = float(np.percentile(grey[mask > 0], 95)) if np.any(mask) else 255.0
    clean = grey.copy()
    cv2.fillPoly(clean, list(np.round(img_q * 16).astype(np.int32)), int(round(white)), cv2.LINE_8, 4)
    # per corner, the shortest distance to a neighbouring corner in the image (oblique views
    # shrink one direction): the window stays well inside it, grouped by window size
    step = np.array([[1, 0], [-1, 0], [0, 1], [0, -1]], dtype=float) * pattern.size
    nb = cv2.perspectiveTransform((obj[:, None, :] + step[None]).reshape(-1, 1, 2), H).reshape(len(obj), 4, 2)
    local = np.linalg.norm(nb - pts[:, None, :], axis=2).min(axis=1)
    ref, halves = _refine(clean, pts, local, 0.33)
    moved = np.linalg.norm(ref - pts, axis=1) > 0.25 * local  # a refinement that ran away
    ref[moved] = pts[moved]
    return ref, halves
