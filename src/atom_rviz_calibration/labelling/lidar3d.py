"""3D LiDAR labelling: the board's points in a cloud, near a seed point that follows the board.

Steps: points within ``radius`` of the seed; a seeded RANSAC plane whose samples come from the
points closest to the seed (within half the board's width, else the 30 nearest) (so the floor or a wall in the same sphere cannot win); the plane's
inliers that are connected to the seed (link distance from the ring spacing at that range) and
no larger than the board; per ring, the first and last board point in azimuth (limit points);
the new seed is the board points' centroid. Pure Python; never imports rospy.
"""
import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

MIN_POINTS = 10
MIN_RINGS = 2
_NONE = {"detected": False, "idxs": [], "idxs_limit_points": [], "plane": [0.0, 0.0, 0.0, 0.0],
         "centre": [0.0, 0.0, 0.0]}


def _none(seed):
    out = dict(_NONE)
    out["centre"] = [float(v) for v in np.ravel(seed)[:3]] if np.size(seed) >= 3 else out["centre"]
    return out


def rings_from_elevation(points, tolerance_deg=0.5):
    """Ring ids (n,) for a cloud without a ring field: clusters of the elevation angle."""
    el = np.degrees(np.arctan2(points[:, 2], np.hypot(points[:, 0], points[:, 1])))
    order = np.argsort(el)
    breaks = np.concatenate([[0], np.cumsum(np.diff(el[order]) > tolerance_deg)])
    rings = np.empty(len(points), dtype=int)
    rings[order] = breaks
    return rings


def _ransac(pts, core, threshold, rng, iterations=150):
    best, best_n = None, -1
    for _ in range(iterations):
        a, b, c = pts[rng.choice(core, 3, replace=False)]
        n = np.cross(b - a, c - a)
        norm = np.linalg.norm(n)
        if norm < 1e-9:
            continue
        n /= norm
        count = np.count_nonzero(np.abs((pts - a) @ n) < threshold)
        if count > best_n:
            best, best_n = (n, a), count
    return best


def _fit_plane(pts):
    c = pts.mean(axis=0)
    n = np.linalg.svd(pts - c, full_matrices=False)[2][2]
    return n, c


def label_cloud(points, rings, seed, pattern, radius=None, threshold=0.03, rng_seed=0):
    """Find the board's points in a 3D LiDAR cloud.

    Parameters
    ----------
    points : ndarray, shape (n, 3)
        Cloud in the sensor's frame, metres (non-finite rows are ignored).
    rings : ndarray, shape (n,), or None
        Ring (laser) index per point; estimated from the elevation angle when None.
    seed : ndarray, shape (3,)
        A point near the board's centre, sensor frame, metres.
    pattern : atom_rviz_calibration.patterns.Pattern
    radius : float, optional
        Search radius around the seed, metres (default: 1.25 x the board's half-diagonal).
    threshold : float
        Plane inlier distance, metres (3 sigma of 1 cm range noise).
    rng_seed : int
        RANSAC seed.

    Returns
    -------
    dict
        ``detected`` (bool), ``idxs`` (list of int, board points), ``idxs_limit_points`` (list of
        int, first/last board point of each ring), ``plane`` [a, b, c, d] (unit normal towards the
        sensor, ``a x + b y + c z + d = 0``), ``centre`` [x, y, z] (the new seed).
    """
    pts = np.asarray(points, dtype=float).reshape(-1, 3)
    seed = np.asarray(seed, dtype=float).ravel()
    if len(pts) == 0 or seed.size < 3 or not np.all(np.isfinite(seed[:3])):
        return _none(seed)
    seed = seed[:3]
    x0, x1, y0, y1 = pattern.extent
    half_diag = 0.5 * np.hypot(x1 - x0, y1 - y0)
    radius = 1.25 * half_diag if radius is None else float(radius)
    finite = np.all(np.isfinite(pts), axis=1)
    dist = np.where(finite, np.linalg.norm(np.where(finite[:, None], pts, 0.0) - seed, axis=1), np.inf)
    near = np.flatnonzero(dist < radius)
    if len(near) < MIN_POINTS:
        return _none(seed)
    core = np.flatnonzero(dist[near] < 0.5 * min(x1 - x0, y1 - y0))
    if len(core) < MIN_POINTS:  # seed off the hit part (e.g. only the board's edge is scanned)
        core = np.argsort(dist[near])[:3 * MIN_POINTS]
    P = pts[near]
    best = _ransac(P, core, threshold, np.random.default_rng(rng_seed))
    if best is None:
        return _none(seed)
    n, a = best
    inl = np.abs((P - a) @ n) < threshold
    n, a = _fit_plane(P[inl])
    inl = np.flatnonzero(np.abs((P - a) @ n) < threshold)
    if len(inl) < MIN_POINTS:
        return _none(seed)
    # connectivity: a link a bit longer than the gap between rings at this range
    rng_m = float(np.median(np.linalg.norm(P[inl], axis=1)))
    link = float(np.clip(1.7 * rng_m * np.deg2rad(2.0), 0.05, 0.3))
    pairs = cKDTree(P[inl]).query_pairs(link, output_type="ndarray")
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(len(inl), len(inl)))
    _, comp = connected_components(graph, directed=False)
    start = np.argmin(np.linalg.norm(P[inl] - seed, axis=1))
    board = near[inl[comp == comp[start]]]
    if len(board) < MIN_POINTS:
        return _none(seed)
    B = pts[board]
    # no larger than the board: spread along the plane's principal axes
    c = B.mean(axis=0)
    axes = np.linalg.svd(B - c, full_matrices=False)[2][:2]
    span = np.ptp((B - c) @ axes.T, axis=0)
    if np.max(span) > 2 * half_diag * 1.15:
        return _none(seed)
    ring_ids = rings_from_elevation(pts) if rings is None else np.asarray(rings).ravel()
    br = ring_ids[board]
    if len(np.unique(br)) < MIN_RINGS:
        return _none(seed)
    az = np.arctan2(B[:, 1], B[:, 0])
    az = (az - np.arctan2(c[1], c[0]) + np.pi) % (2 * np.pi) - np.pi  # no wrap inside the board
    limits = []
    for r in np.unique(br):
        sel = np.flatnonzero(br == r)
        limits += [int(board[sel[np.argmin(az[sel])]]), int(board[sel[np.argmax(az[sel])]])]
    n, a = _fit_plane(B)
    d = -float(n @ a)
    if d < 0:  # normal towards the sensor (origin)
        n, d = -n, -d
    return {"detected": True, "idxs": sorted(int(i) for i in board), "idxs_limit_points": sorted(set(limits)),
            "plane": [float(v) for v in n] + [d], "centre": [float(v) for v in c]}
