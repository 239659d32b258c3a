"""Depth-image labelling: the board's pixels in a depth image, near a seed point that follows the board.

Steps (the image is back-projected with the camera matrix; depth noise grows with the square of
the depth, so every distance threshold ``t`` below is ``t * z^2`` at depth ``z``, metres at 1 m):

1. the seed (a 3D point in the depth camera's optical frame, as for the LiDARs) must lie in front
   of the camera; the pixels whose points lie within ``radius`` of it are its neighbourhood;
2. a seeded RANSAC plane from the neighbourhood pixels closest to the seed; its inliers over the
   whole image, grouped into 4-connected regions that never cross a depth discontinuity (a pixel
   more than ``0.03 z + 3 threshold z^2`` behind its neighbour starts another surface); the region
   holding most of the seed's nearest pixels is grown once more from the plane refitted on it;
3. a region larger than the board is grown again only over pixels whose local surface (normals
   from 3-pixel differences, averaged over 5 x 5) turns less than 40 degrees from the plane's
   normal, then over the plane's other inliers within 4 pixels (the board's edge pixels, whose
   normals mix in the background): a board standing on the floor is cut off it; a region still
   larger than the board (a floor or a wall through the neighbourhood) is set aside and RANSAC
   runs again, up to :data:`MAX_PLANES` times.

Rejection rules (``detected`` False, ``reason`` says which):

- *seed off the board*: the seed is behind the camera, or no valid depth lies within ``radius``
  of it, or the region found does not come within ``radius`` of it;
- *too few points*: the region has fewer than :data:`MIN_POINTS` pixels;
- *plane residual too large*: the RMS distance of the region's points to their plane exceeds
  ``max_rms`` (scaled by ``z^2``), i.e. the surface is not flat;
- *size inconsistent with the board*: the region is more than 15 % longer than the board's
  diagonal, or (seen whole, not touching the image border) shorter than half the board's shorter
  side.

Output (ATOM's depth labels): ``idxs`` are row-major pixel indices ``v * width + u`` of the
board region (every ``stride``-th pixel along both axes, plus every limit pixel),
``idxs_limit_points`` the region's border pixels that are the board's own edge: not on the image
border, next to a pixel with no return or one behind the board's plane (not an occluder in
front). Pure Python; never imports rospy.
"""
import cv2
import numpy as np
from scipy import ndimage

from ...errors import LabellingError

MIN_POINTS = 100
MAX_PLANES = 3
STRIDE = 4
_FOUR = np.array([[0, 1, 0], [1, 1, 1], [0, 1, 0]], dtype=bool)


def _none(seed, reason):
    centre = [float(v) for v in np.ravel(seed)[:3]] if np.size(seed) >= 3 else [0.0, 0.0, 0.0]
    return {"detected": False, "idxs": [], "idxs_limit_points": [], "plane": [0.0, 0.0, 0.0, 0.0],
            "centre": centre, "reason": reason}


def depth_metres(image):
    """Depth (h, w) float metres (NaN = no return) of a 16UC1 (millimetres) or 32FC1 (metres) image."""
    img = np.asarray(image)
    if img.ndim != 2 or img.size == 0:
        raise LabellingError(f"a depth image must be 2-D (h, w), got shape {img.shape}")
    if img.dtype.kind in "ui":
        z = img.astype(float) / 1000.0
    elif img.dtype.kind == "f":
        z = img.astype(float)
    else:
        raise LabellingError(f"a depth image must be uint16 millimetres or float metres, got {img.dtype}")
    z[~np.isfinite(z) | (z <= 0)] = np.nan
    return z


def labels_from_mask(mask, occluded=None, stride=STRIDE):
    """``idxs`` / ``idxs_limit_points`` (row-major pixel indices) of a board region ``mask`` (h, w) bool.

    Limit pixels: region pixels with a 4-neighbour outside the (hole-filled) region, not on the
    image border and, when ``occluded`` (h, w) bool is given, not next to an occluding pixel.
    Board pixels: every ``stride``-th pixel of the region along both axes, plus the limit pixels.
    """
    filled = ndimage.binary_fill_holes(mask)
    outside = ~filled
    edge = np.zeros_like(mask)
    edge[1:-1, 1:-1] = mask[1:-1, 1:-1] & (outside[:-2, 1:-1] | outside[2:, 1:-1] | outside[1:-1, :-2]
                                            | outside[1:-1, 2:])
    if occluded is not None:
        near_occluder = ndimage.binary_dilation(occluded, _FOUR)
        edge &= ~near_occluder
    grid = np.zeros_like(mask)
    grid[::stride, ::stride] = True
    board = (mask & grid) | edge
    return np.flatnonzero(board.ravel()), np.flatnonzero(edge.ravel())


def _fit_plane(P):
    """Least-squares plane ``(unit normal (3,), centroid (3,))`` of points ``P`` (k, 3)."""
    c = P.mean(axis=0)
    return np.linalg.eigh(np.cov((P - c).T))[1][:, 0], c


def _ransac(P, scale, threshold, rng, iterations=150):
    """Best plane (normal, point) of ``iterations`` triplets of ``P`` (k, 3); inliers within
    ``threshold * scale``."""
    if len(P) < 3:
        return None
    if len(P) > 2000:  # score the hypotheses on a sample: enough to rank planes
        pick = rng.choice(len(P), 2000, replace=False)
        P, scale = P[pick], scale[pick]
    tri = P[rng.integers(0, len(P), size=(iterations, 3))]
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    norm = np.linalg.norm(n, axis=1)
    ok = norm > 1e-12
    if not np.any(ok):
        return None
    n, o = n[ok] / norm[ok, None], tri[ok, 0]
    counts = np.count_nonzero(np.abs(P @ n.T - np.sum(n * o, axis=1)) < (threshold * scale)[:, None], axis=0)
    k = int(np.argmax(counts))
    return n[k], o[k]


def _behind_a_jump(z, jump):
    """(h, w) bool: pixels with a 4-neighbour nearer by more than ``jump`` (h, w) metres (the far
    side of a depth discontinuity, e.g. the floor seen just past the board's edge)."""
    far = np.nan_to_num(z - jump, nan=-np.inf)  # a pixel without a return is never behind a jump
    near = np.nan_to_num(z, nan=np.inf)         # nor in front of one
    out = np.zeros(z.shape, dtype=bool)
    out[1:] |= near[:-1] < far[1:]
    out[:-1] |= near[1:] < far[:-1]
    out[:, 1:] |= near[:, :-1] < far[:, 1:]
    out[:, :-1] |= near[:, 1:] < far[:, :-1]
    return out


def _local_normals(pts, step=3, box=5):
    """Unit surface normals (h, w, 3) from the points (h, w, 3): the cross product of the
    differences ``step`` pixels apart along each image axis, averaged over ``box`` x ``box``
    pixels (zero where no return is involved)."""
    P = np.nan_to_num(pts, nan=0.0).astype(np.float32)
    ok = np.isfinite(pts[..., 2])
    h, w = ok.shape
    c = (slice(step, h - step), slice(step, w - step))
    dx = P[step:h - step, 2 * step:] - P[step:h - step, :w - 2 * step]
    dy = P[2 * step:, step:w - step] - P[:h - 2 * step, step:w - step]
    good = ok[step:h - step, 2 * step:] & ok[step:h - step, :w - 2 * step] & ok[2 * step:, step:w - step] \
        & ok[:h - 2 * step, step:w - step]
    n = np.zeros((h, w, 3), np.float32)
    n[c] = np.cross(dx, dy) * good[..., None]
    n /= np.maximum(np.linalg.norm(n, axis=2, keepdims=True), 1e-12)  # each pixel weighs alike
    n = cv2.blur(n, (box, box), borderType=cv2.BORDER_CONSTANT)
    return n / np.maximum(np.linalg.norm(n, axis=2, keepdims=True), 1e-12)


class _Image:
    """The back-projected image and the board's sizes, shared by the RANSAC rounds."""

    #: a pixel whose surface turns more than this from the plane's normal is another surface (a
    #: floor meeting the board's edge); the region's own edge pixels are taken back afterwards
    MAX_TURN = np.deg2rad(40.0)
    GROW = 4  # pixels: how far the region grows back over pixels of doubtful normal

    def __init__(self, z, K, pattern, threshold):
        self.z, self.h, self.w = z, z.shape[0], z.shape[1]
        v, u = np.indices(z.shape)
        self.ray = np.dstack([(u - K[0, 2]) / K[0, 0], (v - K[1, 2]) / K[1, 1], np.ones(z.shape)])
        self.pts = self.ray * z[..., None]
        self.valid = np.isfinite(z)
        self.scale = np.where(self.valid, np.nan_to_num(z) ** 2, np.inf)  # noise grows with z^2
        # a neighbour's depth may differ by the slope of a steep board plus noise, not more
        self.connectable = self.valid & ~_behind_a_jump(z, 0.03 * np.nan_to_num(z) + 3 * threshold * self.scale)
        self._normals = None
        x0, x1, y0, y1 = pattern.extent
        self.diag, self.short = float(np.hypot(x1 - x0, y1 - y0)), float(min(x1 - x0, y1 - y0))

    def region(self, n, a, threshold, excluded, seed_px, facing=False):
        """The 4-connected plane inliers (h, w) bool holding most of the seed pixels ``seed_px`` (k,);
        with ``facing``, grown only over pixels whose surface faces like the plane (see
        :data:`MAX_TURN`), then over the other inliers within :data:`GROW` pixels."""
        dist = np.abs((self.pts - a) @ n)
        inl = self.connectable & ~excluded & (np.nan_to_num(dist, nan=np.inf) < threshold * self.scale)
        if facing:
            if self._normals is None:
                self._normals = _local_normals(self.pts)
            core = _seed_component(inl & (np.abs(self._normals @ n) > np.cos(self.MAX_TURN)), seed_px)
            if core is None:
                return None
            # the edge pixels (whose normals mix in the background) back, within GROW pixels of the core
            grown = ndimage.binary_dilation(core, _FOUR, iterations=self.GROW) & inl
            return _seed_component(grown, np.flatnonzero(core.ravel())[:1])
        return _seed_component(inl, seed_px)


def _seed_component(mask, seed_px):
    """The 4-connected component of ``mask`` (h, w) holding most of the pixels ``seed_px``, or None."""
    lab, _ = ndimage.label(mask, _FOUR)
    hits = lab.ravel()[seed_px]
    hits = hits[hits > 0]
    return None if len(hits) == 0 else lab == np.bincount(hits).argmax()


def label_depth(image, K, seed, pattern, radius=None, threshold=0.01, max_rms=0.004, stride=STRIDE,
                rng_seed=0):
    """Find the board's pixels in a depth image.

    Parameters
    ----------
    image : ndarray, shape (h, w)
        uint16 millimetres (16UC1) or float metres (32FC1); 0 / NaN = no return.
    K : ndarray, shape (3, 3)
        The depth camera's matrix (its CameraInfo K).
    seed : ndarray, shape (3,)
        A point near the board's centre in the depth camera's optical frame, metres.
    pattern : atom_rviz_calibration.geometry.patterns.Pattern
    radius : float, optional
        Neighbourhood of the seed, metres (default 1.25 x the board's half-diagonal).
    threshold : float
        Plane inlier distance at 1 m depth, metres (grows with z^2).
    max_rms : float
        Largest RMS plane residual at 1 m depth, metres (grows with z^2).
    stride : int
        Board pixels kept along each image axis (every ``stride``-th).
    rng_seed : int
        RANSAC seed.

    Returns
    -------
    dict
        ``detected`` (bool), ``idxs`` (list of int), ``idxs_limit_points`` (list of int),
        ``plane`` [a, b, c, d] (unit normal towards the camera), ``centre`` [x, y, z] (the new
        seed, metres) and ``reason`` (why not detected; empty when detected).
    """
    if K is None:
        raise LabellingError("labelling a depth image needs its camera matrix (no CameraInfo yet)")
    K = np.asarray(K, dtype=float).reshape(3, 3)
    z = depth_metres(image)
    seed = np.asarray(seed, dtype=float).ravel()
    if seed.size < 3 or not np.all(np.isfinite(seed[:3])):
        return _none(seed, "seed is not a 3D point")
    seed = seed[:3]
    if seed[2] <= 0:
        return _none(seed, "seed off the board (behind the camera)")
    im = _Image(z, K, pattern, threshold)
    radius = 0.625 * im.diag if radius is None else float(radius)
    dist = np.linalg.norm(np.nan_to_num(im.pts, nan=np.inf) - seed, axis=2)
    rng = np.random.default_rng(rng_seed)
    excluded = np.zeros(z.shape, dtype=bool)
    why = "seed off the board (no depth within {:.2f} m of it)".format(radius)
    for attempt in range(2 * MAX_PLANES):
        facing = attempt % 2 == 1  # a region too large is first retried with the surface normals
        near = np.flatnonzero(((dist < radius) & ~excluded).ravel())
        if len(near) < 3:
            return _none(seed, why)
        core = near[dist.ravel()[near] < 0.5 * im.short]
        if len(core) < min(MIN_POINTS, len(near)):  # the seed near the board's edge: its nearest pixels
            core = near[np.argsort(dist.ravel()[near])[:3 * MIN_POINTS]]
        P = im.pts.reshape(-1, 3)
        best = _ransac(P[core], im.scale.ravel()[core], threshold, rng)
        if best is None:
            return _none(seed, why)
        n, a = best
        mask = im.region(n, a, threshold, excluded, core, facing)
        if mask is None or mask.sum() < 3:
            return _none(seed, why)
        n, a = _fit_plane(im.pts[mask])
        mask = im.region(n, a, threshold, excluded, core, facing) if mask.sum() >= MIN_POINTS else mask
        if mask is None:
            return _none(seed, why)
        B = im.pts[mask]
        if len(B) >= MIN_POINTS:
            n, a = _fit_plane(B)
        c = B.mean(axis=0)
        axes = np.linalg.eigh(np.cov((B - c).T))[1][:, 1:].T if len(B) >= 3 else np.eye(3)[:2]
        length = float(np.max(np.ptp((B - c) @ axes.T, axis=0))) if len(B) >= 3 else 0.0
        if length > 1.15 * im.diag:  # a floor or a wall (or the board on one): look again, then set it aside
            if facing:
                excluded |= mask
            why = f"size inconsistent with the board (a flat region {length:.2f} m long, the board's diagonal " \
                  f"is {im.diag:.2f} m)"
            continue
        break
    else:
        return _none(seed, why)
    if np.min(np.linalg.norm(B - seed, axis=1)) > radius:
        return _none(seed, f"seed off the board (the nearest flat region is more than {radius:.2f} m away)")
    if len(B) < MIN_POINTS:
        return _none(seed, f"too few points ({len(B)} board pixels, at least {MIN_POINTS})")
    res = (B - a) @ n / im.scale[mask]
    rms = float(np.sqrt(np.mean(res ** 2)))
    if rms > max_rms:
        return _none(seed, f"plane residual too large ({rms * 1e3:.1f} mm RMS at 1 m, at most {max_rms * 1e3:.1f})")
    rows, cols = np.nonzero(mask)
    on_border = rows.min() == 0 or cols.min() == 0 or rows.max() == im.h - 1 or cols.max() == im.w - 1
    if not on_border and length < 0.5 * im.short:
        return _none(seed, f"size inconsistent with the board (a flat region {length:.2f} m long, the board is "
                           f"{im.short:.2f} m across)")
    # an occluder: a valid pixel clearly in front of the board's plane (depth below the plane's)
    with np.errstate(divide="ignore", invalid="ignore"):
        plane_z = (n @ a) / (im.ray @ n)
    occluded = im.valid & ~mask & (z < plane_z - threshold * im.scale)
    idxs, limits = labels_from_mask(mask, occluded, stride)
    d = -float(n @ a)
    if d < 0:
        n, d = -n, -d
    return {"detected": True, "idxs": [int(i) for i in idxs], "idxs_limit_points": [int(i) for i in limits],
            "plane": [float(v) for v in n] + [d], "centre": [float(v) for v in c], "reason": ""}
