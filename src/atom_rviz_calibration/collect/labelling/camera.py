"""Corner detection in camera images: chessboard and ChArUco, with sub-pixel refinement.

Corner ids follow geometry.Pattern: ``id = iy * nx + ix`` at ``(ix * size, iy * size, 0)`` in the
pattern frame, x along ``dimension.x``. Rejection rules:

- chessboard: the full ``nx x ny`` grid must be found (``findChessboardCorners``), else
  ``detected: False``. The mirror ambiguity of the grid is resolved by handedness (a camera sees
  the printed face with x to the right of y) and the 180-degree ambiguity by the colours of the
  ``(nx - 1) x (ny - 1)`` inner squares, which are always whole (the outer squares may be cut by
  the board's edge): the inner square at corner 0 is black, as printed by the demo and by OpenCV
  (square (0, 0) black). The orientation is used only when at least
  :data:`ORIENTATION_AGREEMENT` of the inner squares agree with it and dark and light squares
  differ by :data:`ORIENTATION_CONTRAST` grey levels; a board with ``nx + ny`` even looks the
  same turned by 180 degrees and is always ambiguous. An ambiguous board gives ``detected:
  False`` with the ``reason``.
- ChArUco: at least :data:`MIN_CHARUCO_CORNERS` interpolated corners whose sub-pixel window
  lies inside the image (corners closer to the image border than the window are dropped: their
  refinement is clipped and biased), else ``detected: False``.

Images larger than :data:`SEARCH_SIZE` pixels (e.g. 1920x1080, 3840x2160) are searched
downscaled to it (the chessboard grid with OpenCV's fast check, ChArUco markers); every corner is
then interpolated and refined at full resolution, so the corners are those a full-resolution
search gives (to a few hundredths of a pixel) at a fraction of the time. Board squares must then
span at least ~8 px of the downscaled image (24 px in a 3840x2160 one).

The ArUco / ChArUco calls go through :mod:`atom_rviz_calibration.cvcompat` (every OpenCV version
labels the same board alike). Pure Python; never imports rospy.
"""
import cv2
import numpy as np

from ...cvcompat import aruco_dictionary, charuco_board, detect_charuco, detect_markers  # noqa: F401 (collect.labelling exports the first two)
from ...errors import LabellingError

MIN_CHARUCO_CORNERS = 6
#: Fraction of a chessboard's inner squares whose colour must agree with the chosen orientation.
ORIENTATION_AGREEMENT = 0.9
#: Grey levels (0-255) between the mean dark and mean light inner square, at least.
ORIENTATION_CONTRAST = 10.0
_SUBPIX = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 50, 0.001)
#: Larger side (px) above which an image is searched downscaled to this size.
SEARCH_SIZE = 1280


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
    """cornerSubPix per corner with a window half-size of ``factor`` (scalar or (n,)) x its shortest
    distance to a neighbouring corner (``local``, (n,) px; oblique views shrink one direction),
    grouped by window size. Returns the refined points (n, 2) and the half-sizes (n,)."""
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


def _sample(grey, pts):
    """Bilinear grey levels at ``pts`` (..., 2) pixels (clipped to the image)."""
    h, w = grey.shape
    x = np.clip(pts[..., 0], 0, w - 1.001)
    y = np.clip(pts[..., 1], 0, h - 1.001)
    x0, y0 = np.floor(x).astype(int), np.floor(y).astype(int)
    fx, fy = x - x0, y - y0
    g = lambda yy, xx: grey[yy, xx].astype(float)  # noqa: E731 (only the sampled pixels, never the whole image)
    return ((1 - fx) * (1 - fy) * g(y0, x0) + fx * (1 - fy) * g(y0, x0 + 1)
            + (1 - fx) * fy * g(y0 + 1, x0) + fx * fy * g(y0 + 1, x0 + 1))


def inner_square_levels(grey, grid):
    """Mean grey level of the centre of every inner square of a corner grid.

    Parameters
    ----------
    grey : ndarray, shape (h, w), uint8
    grid : ndarray, shape (ny, nx, 2)
        Corner pixels, row-major.

    Returns
    -------
    ndarray, shape (ny - 1, nx - 1)
        Square ``(iy, ix)`` lies between corners ``(ix, iy)`` and ``(ix + 1, iy + 1)``; sampled on
        a 3 x 3 lattice over its middle (bilinear in its four corners, so lens distortion and
        perspective do not matter).
    """
    a, b, c, d = grid[:-1, :-1], grid[:-1, 1:], grid[1:, 1:], grid[1:, :-1]
    levels = []
    for u in (0.3, 0.5, 0.7):
        for v in (0.3, 0.5, 0.7):
            p = (1 - u) * (1 - v) * a + u * (1 - v) * b + u * v * c + (1 - u) * v * d
            levels.append(_sample(grey, p))
    return np.mean(levels, axis=0)


def chessboard_orientation(grey, grid):
    """Whether a handedness-corrected grid must turn by 180 degrees, from its inner squares' colours.

    Parameters
    ----------
    grey : ndarray, shape (h, w), uint8
    grid : ndarray, shape (ny, nx, 2)

    Returns
    -------
    (turn, agreement, contrast, reason)
        ``turn`` (bool or None when ambiguous); ``agreement``: fraction of inner squares whose
        colour fits the chosen orientation, in [0.5, 1]; ``contrast``: mean light minus mean dark
        square, grey levels; ``reason``: "" or why the orientation is ambiguous.
    """
    ny, nx = grid.shape[:2]
    if (nx + ny) % 2 == 0 or nx < 2 or ny < 2:
        return None, 0.5, 0.0, (f"chessboard {nx}x{ny} looks the same turned by 180 degrees (its "
                                "orientation is ambiguous: use nx + ny odd, e.g. 9x6)")
    levels = inner_square_levels(grey, grid)
    iy, ix = np.mgrid[0:ny - 1, 0:nx - 1]
    black = (ix + iy) % 2 == 0  # with these ids: the square at corner 0 is black
    dark = levels < np.median(levels)
    agree = float(np.mean(dark == black))
    turn = agree < 0.5
    agreement = max(agree, 1.0 - agree)
    contrast = float(abs(np.mean(levels[~black]) - np.mean(levels[black])))
    if agreement < ORIENTATION_AGREEMENT or contrast < ORIENTATION_CONTRAST:
        return None, agreement, contrast, (
            f"chessboard orientation ambiguous: {agreement:.0%} of the inner squares agree, contrast "
            f"{contrast:.0f} grey levels (needs {ORIENTATION_AGREEMENT:.0%} and {ORIENTATION_CONTRAST:.0f})")
    return turn, agreement, contrast, ""


def _canonical_chessboard(grey, pts, nx, ny):
    """Reorder a full grid (n, 2) so that row-major ids match geometry.Pattern (see module docstring).

    Returns ``(pts (n, 2) or None, agreement, reason)``; None when the orientation is ambiguous.
    """
    grid = pts.reshape(ny, nx, 2)
    ex, ey = grid[0, 1] - grid[0, 0], grid[1, 0] - grid[0, 0]
    if ex[0] * ey[1] - ex[1] * ey[0] < 0:  # mirrored labelling: flip the rows
        grid = grid[::-1]
    turn, agreement, _, reason = chessboard_orientation(grey, grid)
    if turn is None:
        return None, agreement, reason
    if turn:
        grid = grid[::-1, ::-1]
    return np.ascontiguousarray(grid).reshape(-1, 2), agreement, ""


def _downscaled(grey):
    """``(small, (sx, sy))``: ``grey`` area-downscaled so its larger side is :data:`SEARCH_SIZE`
    (unchanged when already smaller), and the full / small size ratio per axis."""
    h, w = grey.shape
    if max(h, w) <= SEARCH_SIZE:
        return grey, (1.0, 1.0)
    f = SEARCH_SIZE / float(max(h, w))
    sw, sh = max(int(round(w * f)), 1), max(int(round(h * f)), 1)
    return cv2.resize(grey, (sw, sh), interpolation=cv2.INTER_AREA), (w / float(sw), h / float(sh))


def _upscaled(pts, ratio):
    """Pixel positions (..., 2) of a downscaled image in the full one (pixel centres at integers)."""
    return (np.asarray(pts, dtype=np.float64) + 0.5) * np.asarray(ratio) - 0.5


def _find_chessboard(grey, nx, ny):
    """``(nx * ny, 2)`` float corners of a full chessboard grid in OpenCV's order, or None.

    A large image is searched downscaled with the fast check (a frame without a board costs
    milliseconds, where a full-resolution search of a cluttered 4K frame can take minutes)."""
    flags = cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE
    small, ratio = _downscaled(grey)
    if small is not grey:
        flags |= cv2.CALIB_CB_FAST_CHECK
    found, pts = cv2.findChessboardCorners(small, (nx, ny), flags=flags)
    if not found or pts is None or len(pts) != nx * ny:
        return None
    return _upscaled(pts.reshape(-1, 2), ratio) if small is not grey else pts.reshape(-1, 2).astype(float)


def _find_charuco(grey, pattern, K, D):
    """ChArUco ``(ids (n,), pts (n, 2))``: markers found in the (downscaled) image, corners
    interpolated and refined by OpenCV at full resolution."""
    small, ratio = _downscaled(grey)
    if small is grey:
        return detect_charuco(grey, pattern, K, D)
    board = charuco_board(pattern)
    corners, ids = detect_markers(small, board.dictionary)
    if ids is None or len(ids) == 0:
        return np.zeros(0, dtype=int), np.zeros((0, 2), dtype=np.float32)
    corners = [_upscaled(c, ratio).astype(np.float32) for c in corners]
    return board.interpolate(grey, corners, ids, K, D)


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
        sorted by id (empty when not detected). Chessboards add ``reason`` (why not detected, or
        "") and ``orientation_agreement`` (see :func:`chessboard_orientation`).
    """
    grey = _grey(image)
    none = {"detected": False, "idxs": []}
    nx, ny = pattern.nx, pattern.ny
    if pattern.type == "chessboard":
        pts = _find_chessboard(grey, nx, ny)
        if pts is None:
            return dict(none, reason=f"no full {nx}x{ny} chessboard found", orientation_agreement=0.0)
        grid = pts.reshape(ny, nx, 2)
        local = np.full((ny, nx), np.inf)
        dx = np.linalg.norm(np.diff(grid, axis=1), axis=2)  # (ny, nx - 1)
        dy = np.linalg.norm(np.diff(grid, axis=0), axis=2)  # (ny - 1, nx)
        local[:, :-1] = np.minimum(local[:, :-1], dx)
        local[:, 1:] = np.minimum(local[:, 1:], dx)
        local[:-1, :] = np.minimum(local[:-1, :], dy)
        local[1:, :] = np.minimum(local[1:, :], dy)
        # corners on the grid's border get a smaller window: the outer squares may be cut short by
        # the board's edge, whose gradient would pull a larger window outwards
        factor = np.full((ny, nx), 0.4)
        factor[0, :] = factor[-1, :] = factor[:, 0] = factor[:, -1] = 0.2
        pts, _ = _refine(grey, grid.reshape(-1, 2), local.ravel(), factor.ravel())
        pts, agreement, reason = _canonical_chessboard(grey, pts, nx, ny)
        if pts is None:
            return dict(none, reason=reason, orientation_agreement=agreement)
        return dict(_result(np.arange(nx * ny), pts), reason="", orientation_agreement=agreement)
    if pattern.type != "charuco":
        raise LabellingError(f"pattern {pattern.name}: pattern_type {pattern.type!r} is not chessboard or charuco")
    ch_ids, ch_pts = _find_charuco(grey, pattern, K, D)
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


def _white_level(grey, outline16):
    """95th percentile (linear interpolation) of the grey levels inside a convex outline (m, 2)
    given in 1/16 px, or 255 when it covers no pixel; from a histogram of its bounding box."""
    h, w = grey.shape
    lo = np.clip(np.floor(outline16.min(axis=0) / 16.0).astype(int) - 1, 0, [w, h])
    hi = np.clip(np.ceil(outline16.max(axis=0) / 16.0).astype(int) + 2, 0, [w, h])
    if np.any(hi <= lo):
        return 255.0
    roi = grey[lo[1]:hi[1], lo[0]:hi[0]]
    mask = np.zeros_like(roi)
    cv2.fillConvexPoly(mask, (outline16 - 16 * lo).astype(np.int32), 255, cv2.LINE_8, 4)
    counts = cv2.calcHist([np.ascontiguousarray(roi)], [0], mask, [256], [0, 256]).ravel().astype(np.int64)
    n = int(counts.sum())
    if n == 0:
        return 255.0
    rank = 0.95 * (n - 1)
    k = int(np.floor(rank))
    cum = np.cumsum(counts)
    a, b = float(np.searchsorted(cum, k + 1)), float(np.searchsorted(cum, min(k + 2, n)))
    return a + (b - a) * (rank - k)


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
    white = _white_level(grey, np.round(outline * 16).astype(np.int32))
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
