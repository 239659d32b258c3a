"""Per-point residuals of LiDAR and depth sensors (board points and limit points) with their
Jacobians w.r.t. right twists of the sensor's and the pattern's pose (see :mod:`.residuals`).

Points are transformed per view segment (rows are sorted by view), so no (n, 4, 4) gathers are
made for clouds with many points. Pure numpy.
"""
import numpy as np


def segments(ci):
    """(view, start, stop) runs of a sorted view-index array."""
    if len(ci) == 0:
        return []
    cuts = np.flatnonzero(np.diff(ci)) + 1
    starts, stops = np.r_[0, cuts], np.r_[cuts, len(ci)]
    return list(zip(ci[starts].tolist(), starts.tolist(), stops.tolist()))


def map_rows(J12, ci, D, segs=None):
    """``J12 (m, 12) @ D[ci]`` per view segment -> (m, U)."""
    out = np.empty((len(J12), D.shape[2]))
    for v, a, b in (segs if segs is not None else segments(ci)):
        out[a:b] = J12[a:b] @ D[v]
    return out


def extents(problem):
    """(V, 4) ``xmin, xmax, ymin, ymax`` of every view's pattern, metres."""
    ext = np.array([p.pattern.extent for p in problem.patterns])
    return ext[problem.view_pattern]


def edge_rows(problem, Xp, is_limit, ci):
    """Unit row ``e`` (n, 3) and offset ``o`` (n,) with residual ``e . X - o`` for every point.

    Board points: distance to the plane (``e = z``). Limit points: signed distance to the nearest
    board edge of their view's pattern, positive inside (``x - xmin``, ``xmax - x``, ``y - ymin``,
    ``ymax - y``).
    """
    n = len(Xp)
    e = np.zeros((n, 3))
    o = np.zeros(n)
    e[:, 2] = 1.0
    if is_limit.any():
        x0, x1, y0, y1 = extents(problem)[ci[is_limit]].T
        L = Xp[is_limit]
        d = np.column_stack([L[:, 0] - x0, x1 - L[:, 0], L[:, 1] - y0, y1 - L[:, 1]])
        k = np.argmin(np.abs(d), axis=1)
        el = np.zeros((len(L), 3))
        el[k == 0, 0], el[k == 1, 0], el[k == 2, 1], el[k == 3, 1] = 1.0, -1.0, 1.0, -1.0
        e[is_limit] = el
        o[is_limit] = np.column_stack([x0, -x1, y0, -y1])[np.arange(len(L)), k]
    return e, o


def rotate(M, v, ci, segs, transpose=False):
    """Rows v_i -> M[ci_i] @ v_i (or v_i @ M[ci_i] with transpose=True): per view segment when
    views hold many rows, else gathered."""
    if len(v) < 300 * max(len(segs), 1):
        return np.einsum("nji,nj->ni" if transpose else "nij,nj->ni", M[ci], v)
    out = np.empty_like(v)
    for c, a, b in segs:
        out[a:b] = v[a:b] @ (M[c] if transpose else M[c].T)
    return out


def _cross_into(out, a, b, sign=1.0):
    out[:, 0] = sign * (a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1])
    out[:, 1] = sign * (a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2])
    out[:, 2] = sign * (a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0])


def _beam_weighting(problem, s, pr, lim, p, Xp, ray, rp, rows):
    """Row weights of the LiDAR residuals ``pr`` (n,), and the points the Jacobian rows are taken at.

    With ``lidar_residual == "range"``, board points give the range error along the beam (range
    noise is along the beam, and the beam direction is noise-free): r = plane distance /
    cos(incidence); exact Gauss-Newton rows are the plane rows taken at the beam's intersection
    with the current plane, divided by cos. Limit points keep weight 1/sigma. Otherwise
    (point-to-plane) the weights are ``sqrt(w) / sigma``.

    ``rp()`` gives the beams ``ray`` (n, 3, data frame) in the pattern frame; it is only called in
    range mode. Returns ``(p, Xp, sw)``.
    """
    lim_sw = 1.0 / (s.sigma_limit * (s.limit_factor if rows is None else s.limit_factor[rows]))
    if problem.options.lidar_residual != "range":
        return p, Xp, np.where(lim, lim_sw, np.sqrt(s.w if rows is None else s.w[rows]) / s.sigma)
    mc = problem.options.min_cos_incidence
    beam = rp()
    c = np.where(np.abs(beam[:, 2]) < mc, np.copysign(mc, beam[:, 2]), beam[:, 2])
    step = np.where(lim, 0.0, pr / c)
    f = s.noise_scale if rows is None else s.noise_scale[rows]
    return p - step[:, None] * ray, Xp - step[:, None] * beam, np.where(lim, lim_sw, 1.0 / (c * s.sigma * f))


def _scale(s, lim, rows):
    """Per-row unit factors of a LiDAR block (see :func:`.residuals.units`)."""
    f = s.limit_factor if rows is None else s.limit_factor[rows]
    return np.where(lim, s.sigma_limit * f / s.sigma, s.noise_scale if rows is None else s.noise_scale[rows])


def lidar_block(problem, s, state, G, jac, maps, Block, rows=None):
    """Per-point residuals of sensor ``s`` (all rows, or the subset ``rows``); ``G`` (V, 4, 4) =
    data frame -> pattern per view; ``Block`` the block class to return."""
    ci, p, lim, off, ray = s.ci, s.points, s.is_limit, s.limit_offset, s.ray
    if rows is not None:
        ci, p, lim, off, ray = ci[rows], p[rows], lim[rows], off[rows], ray[rows]
    segs = segments(ci)
    R, t = G[:, :3, :3], G[:, :3, 3]
    Xp = rotate(R, p, ci, segs)
    if len(p) < 300 * max(len(segs), 1):
        Xp += t[ci]
    else:
        for c, a, b in segs:
            Xp[a:b] += t[c]
    e, o = edge_rows(problem, Xp, lim, ci)
    pr = np.einsum("ni,ni->n", e, Xp) - (o + off)
    p, Xp, sw = _beam_weighting(problem, s, pr, lim, p, Xp, ray, lambda: rotate(R, ray, ci, segs), rows)
    r = pr * sw
    if not jac:
        return Block(s, r, ci, limit=lim, scale=_scale(s, lim, rows))
    n = len(r)
    J12 = np.empty((n, 12))
    eR = rotate(R, e, ci, segs, transpose=True)      # e_i @ R[v]: the row in the data frame
    _cross_into(J12[:, :3], eR, p, -1.0)
    J12[:, 3:6] = eR
    _cross_into(J12[:, 6:9], e, Xp)
    J12[:, 9:] = -e
    J12 *= sw[:, None]
    D, gcols = maps.for_sensor(problem, s, state)
    Jg = map_rows(J12, ci, D, segs)
    Jl = maps.local_rows(J12[:, 6:], ci)
    return Block(s, r, ci, Jg, gcols.astype(int), Jl, lim, _scale(s, lim, rows))
