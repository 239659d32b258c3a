"""2D LiDAR labelling: the contiguous run of scan points on the board, near a seed point.

The beam whose point is nearest the seed starts a run that grows to both sides while consecutive
points stay closer than a jump threshold (the board floats in free space, so its edges are range
jumps). The run is accepted if it has at least :data:`MIN_POINTS` points, is a straight line
(RMS of the line fit below ``threshold``) and is no longer than the board's diagonal.
Pure Python; never imports rospy.
"""
import numpy as np

MIN_POINTS = 5


def scan_points(ranges, angle_min, angle_increment):
    """Scan points (n, 2) in the sensor frame, metres, and a validity mask (n,)."""
    r = np.asarray(ranges, dtype=float).ravel()
    ang = angle_min + angle_increment * np.arange(len(r))
    valid = np.isfinite(r) & (r > 0)
    rr = np.where(valid, r, 0.0)
    return np.column_stack([rr * np.cos(ang), rr * np.sin(ang)]), valid


def label_scan(ranges, angle_min, angle_increment, seed, pattern, range_max=None, threshold=0.03):
    """Find the board's beams in a LaserScan.

    Parameters
    ----------
    ranges : ndarray, shape (n,)
        Metres; non-finite, non-positive or above ``range_max`` means no return.
    angle_min, angle_increment : float
        Radians.
    seed : ndarray, shape (2,) or (3,)
        A point near the board, sensor frame, metres (z ignored, kept in ``centre``).
    pattern : atom_rviz_calibration.geometry.patterns.Pattern
    range_max : float, optional
    threshold : float
        Line-fit RMS limit, metres.

    Returns
    -------
    dict
        ``detected`` (bool), ``idxs`` (list of int, range indices), ``idxs_limit_points``
        ([first, last] or []), ``centre`` (same length as ``seed``; the new seed).
    """
    seed = np.asarray(seed, dtype=float).ravel()
    none = {"detected": False, "idxs": [], "idxs_limit_points": [], "centre": [float(v) for v in seed]}
    xy, valid = scan_points(ranges, angle_min, angle_increment)
    if range_max is not None:
        valid &= np.asarray(ranges, dtype=float).ravel() <= range_max
    if seed.size not in (2, 3) or not np.all(np.isfinite(seed)) or not np.any(valid):
        return none
    x0, x1, y0, y1 = pattern.extent
    diag = np.hypot(x1 - x0, y1 - y0)
    dist = np.where(valid, np.linalg.norm(xy - seed[:2], axis=1), np.inf)
    i0 = int(np.argmin(dist))
    if dist[i0] > 0.5 * diag:
        return none
    r = np.linalg.norm(xy, axis=1)
    jump = np.zeros(len(xy))
    jump[1:] = np.linalg.norm(np.diff(xy, axis=0), axis=1)
    limit = 0.06 + 4.0 * r * abs(angle_increment)
    ok = np.zeros(len(xy), dtype=bool)
    ok[1:] = valid[1:] & valid[:-1] & (jump[1:] < limit[1:])  # ok[j]: j joins j-1
    starts = np.flatnonzero(~ok)  # a run starts wherever a point does not join its predecessor
    lo = int(starts[starts <= i0].max())
    after = starts[starts > i0]
    hi = int(after.min()) - 1 if len(after) else len(xy) - 1
    seg = xy[lo:hi + 1]
    if len(seg) < MIN_POINTS:
        return none
    c = seg.mean(axis=0)
    u, s, vt = np.linalg.svd(seg - c, full_matrices=False)
    rms = s[1] / np.sqrt(len(seg)) if len(s) > 1 else 0.0
    length = np.linalg.norm(seg[-1] - seg[0])
    if rms > threshold or length > 1.1 * diag or length < 0.05:
        return none
    centre = list(c) + ([float(seed[2])] if seed.size == 3 else [])
    return {"detected": True, "idxs": list(range(lo, hi + 1)), "idxs_limit_points": [lo, hi],
            "centre": [float(v) for v in centre]}
