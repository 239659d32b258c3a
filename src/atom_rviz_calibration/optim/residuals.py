"""Residuals and their analytic Jacobians, vectorised over all measurements of a sensor.

Parametrisation (local increments, re-based after every accepted step): the atomic transform is
``A = A0 @ [R(w) | t]`` and the pattern pose ``B = B0 @ [R(w) | t]``, with ``w`` a rotation vector
(rad) and ``t`` metres, both at zero at the current estimate; parameter order ``[wx wy wz tx ty tz]``.
Intrinsics are absolute ``[fx fy cx cy d...]``.

Residuals are divided by the sensor's noise sigma (dimensionless):
- rgb: projected corner minus detected corner, u and v rows interleaved (px / sigma);
- lidar3d / lidar2d / depth: board points' range error along the beam (or distance to the pattern
  plane) (m / sigma) and limit points' signed in-plane distance to the nearest board edge (m /
  (sigma_limit * limit_factor): the limit points have their own noise, and their edge quantisation
  error is shared along an edge, so one detection's limit points count as two measurements).
Pure numpy / OpenCV; never imports rospy.
"""
from dataclasses import dataclass

import numpy as np

from . import camera as cam
from .moments import MomentBlock, moment_block
from .moments import reweight as _reweight


@dataclass
class State:
    """The estimate: atomic transforms ``A`` {sensor: (4, 4)}, pattern poses ``B`` (Cb, 4, 4)
    (``Cb`` = 1 when the pattern is fixed), intrinsics ``K`` {camera: vector}."""
    A: dict
    B: np.ndarray
    K: dict

    def copy(self):
        return State({k: v.copy() for k, v in self.A.items()}, self.B.copy(), {k: v.copy() for k, v in self.K.items()})


class Layout:
    """Indices of the global parameters (atomic transforms, intrinsics, a fixed pattern pose).

    Per-collection pattern poses (when the pattern is not fixed) are *local* blocks of 6.
    """

    def __init__(self, problem):
        self.atomic, self.intr, n = {}, {}, 0
        self.names = []
        for s in problem.sensors:
            if not s.anchored:
                self.atomic[s.name] = np.arange(n, n + 6)
                self.names += [(s.name, a) for a in ("rx", "ry", "rz", "tx", "ty", "tz")]
                n += 6
        if problem.options.optimize_intrinsics:
            for s in problem.sensors:
                if s.is_camera:
                    k = len(s.intrinsics)
                    self.intr[s.name] = np.arange(n, n + k)
                    self.names += [(s.name + " intrinsics", a) for a in
                                   ["fx", "fy", "cx", "cy"] + [f"d{i}" for i in range(k - 4)]]
                    n += k
        self.pattern = None
        if problem.pattern_fixed:
            self.pattern = np.arange(n, n + 6)
            self.names += [(problem.pattern_name, a) for a in ("rx", "ry", "rz", "tx", "ty", "tz")]
            n += 6
        self.n_global = n
        self.n_local = 0 if problem.pattern_fixed else len(problem.collections)


@dataclass
class Block:
    """Residuals of one sensor. ``Jg`` columns are ``gcols`` of the global vector; ``Jl`` (m, 6) is
    w.r.t. the pattern pose of collection ``ci`` (None when the pattern is fixed)."""
    sensor: object
    r: np.ndarray
    ci: np.ndarray
    Jg: np.ndarray = None
    gcols: np.ndarray = None
    Jl: np.ndarray = None
    limit: np.ndarray = None   # (m,) bool: limit-point rows (LiDAR / depth), None for cameras
    scale: np.ndarray = None   # (m,) r * sensor.sigma * scale is the residual in the sensor's units


def units(b):
    """A per-residual block's residuals in the sensor's units (px or m), shape (m,)."""
    r = b.r * b.sensor.sigma
    return r if b.scale is None else r * b.scale


def inv_rigid(T):
    """Inverse of rigid transforms (..., 4, 4) (transpose, not a general inverse)."""
    out = np.zeros_like(T)
    Rt = np.swapaxes(T[..., :3, :3], -1, -2)
    out[..., :3, :3] = Rt
    out[..., :3, 3] = -np.einsum("...ij,...j->...i", Rt, T[..., :3, 3])
    out[..., 3, 3] = 1.0
    return out


def _pattern_world(problem, state):
    """T_world_pattern per collection, (C, 4, 4)."""
    B = state.B if not problem.pattern_fixed else np.repeat(state.B[:1], len(problem.collections), axis=0)
    return problem.W @ B


def _cam_block(problem, s, state, Twb, jac):
    A = state.A[s.name]
    PA = s.P @ A                                   # world -> calibration_child
    Tws = PA @ s.Q                                 # world -> camera
    M = inv_rigid(Tws) @ Twb                   # pattern -> camera, (C, 4, 4)
    ci, X = s.ci, s.X
    Mr = M[ci]
    x = np.einsum("nij,nj->ni", Mr[:, :3, :3], X) + Mr[:, :3, 3]
    vec = state.K.get(s.name, s.intrinsics)
    if not jac:
        uv = cam.project(x, s.model, vec)
        return Block(s, ((uv - s.uv) / s.sigma).ravel(), np.repeat(ci, 2))
    uv, Jx, Jk = cam.project(x, s.model, vec, jacobian=True)
    N = inv_rigid(PA) @ Twb                    # pattern -> calibration_child
    Nr = N[ci]
    y = np.einsum("nij,nj->ni", Nr[:, :3, :3], X) + Nr[:, :3, 3]
    RQi = np.swapaxes(s.Q[:, :3, :3], 1, 2)[ci]    # calibration_child -> camera rotation
    JQ = Jx @ RQi                                  # (n, 2, 3)
    JM = Jx @ Mr[:, :3, :3]
    cols, parts = [], []
    if not s.anchored:
        parts += [np.cross(JQ, y[:, None, :]), -JQ]
        cols.append(problem.layout.atomic[s.name])
    if s.name in problem.layout.intr:
        parts.append(Jk)
        cols.append(problem.layout.intr[s.name])
    Jp = np.concatenate([-np.cross(JM, X[:, None, :]), JM], axis=2)
    if problem.pattern_fixed:
        parts.append(Jp)
        cols.append(problem.layout.pattern)
        Jl = None
    else:
        Jl = Jp.reshape(-1, 6) / s.sigma
    m = 2 * len(ci)
    Jg = (np.concatenate(parts, axis=2).reshape(m, -1) / s.sigma) if parts else np.zeros((m, 0))
    gcols = np.concatenate(cols) if cols else np.zeros(0, int)
    return Block(s, ((uv - s.uv) / s.sigma).ravel(), np.repeat(ci, 2), Jg, gcols, Jl)


def edge_rows(problem, Xp, is_limit):
    """Unit row ``e`` (n, 3) and offset ``o`` (n,) with residual ``e . X - o`` for every point.

    Board points: distance to the plane (``e = z``). Limit points: signed distance to the nearest
    board edge, positive inside (``x - xmin``, ``xmax - x``, ``y - ymin``, ``ymax - y``).
    """
    n = len(Xp)
    e = np.zeros((n, 3))
    o = np.zeros(n)
    e[:, 2] = 1.0
    if is_limit.any():
        x0, x1, y0, y1 = problem.pattern.extent
        L = Xp[is_limit]
        d = np.column_stack([L[:, 0] - x0, x1 - L[:, 0], L[:, 1] - y0, y1 - L[:, 1]])
        k = np.argmin(np.abs(d), axis=1)
        el = np.zeros((len(L), 3))
        el[k == 0, 0], el[k == 1, 0], el[k == 2, 1], el[k == 3, 1] = 1.0, -1.0, 1.0, -1.0
        e[is_limit] = el
        o[is_limit] = np.array([x0, -x1, y0, -y1])[k]
    return e, o


def _beam_weighting(problem, s, pr, lim, q, Xp, ray, beam_in_pattern, rows):
    """Row weights of the LiDAR residuals ``pr`` (n,), and the points the Jacobian rows are taken at.

    With ``lidar_residual == "range"``, board points give the range error along the beam (range
    noise is along the beam, and the beam direction is noise-free): r = plane distance /
    cos(incidence); exact Gauss-Newton rows are the plane rows taken at the beam's intersection
    with the current plane, divided by cos. Limit points keep weight 1/sigma. Otherwise
    (point-to-plane) the weights are ``sqrt(w) / sigma``.

    ``beam_in_pattern()`` gives the beams ``ray`` (n, 3, sensor frame) in the pattern frame; it is
    only called in range mode. Returns ``(q, Xp, sw)``.
    """
    lim_sw = 1.0 / (s.sigma_limit * (s.limit_factor if rows is None else s.limit_factor[rows]))
    if problem.options.lidar_residual != "range":
        return q, Xp, np.where(lim, lim_sw, np.sqrt(s.w if rows is None else s.w[rows]) / s.sigma)
    mc = problem.options.min_cos_incidence
    rp = beam_in_pattern()
    c = np.where(np.abs(rp[:, 2]) < mc, np.copysign(mc, rp[:, 2]), rp[:, 2])
    step = np.where(lim, 0.0, pr / c)
    return q - step[:, None] * ray, Xp - step[:, None] * rp, np.where(lim, lim_sw, 1.0 / (c * s.sigma))


def _scale(s, lim, rows):
    """Per-row unit factors of a LiDAR block (see :func:`units`)."""
    f = s.limit_factor if rows is None else s.limit_factor[rows]
    return np.where(lim, s.sigma_limit * f / s.sigma, 1.0)


def _lidar_block(problem, s, state, G, jac, rows=None):
    """Per-point LiDAR residuals (all rows, or the subset ``rows``); ``G`` (C, 4, 4) = child -> pattern."""
    if rows is None and len(s.ci) >= 300 * max(len(s.mom_ci), 1):
        return _lidar_block_seg(problem, s, state, G, jac, rows)
    ci, q, lim = s.ci, s.q, s.is_limit
    off = s.limit_offset
    if rows is not None:
        ci, q, lim, off = ci[rows], q[rows], lim[rows], (None if off is None else off[rows])
    Gr = G[ci]
    Xp = np.einsum("nij,nj->ni", Gr[:, :3, :3], q) + Gr[:, :3, 3]
    e, o = edge_rows(problem, Xp, lim)
    if off is not None:
        o = o + off
    pr = np.einsum("ni,ni->n", e, Xp) - o
    ray = s.ray if rows is None else s.ray[rows]
    q, Xp, sw = _beam_weighting(problem, s, pr, lim, q, Xp, ray,
                                lambda: np.einsum("nij,nj->ni", Gr[:, :3, :3], ray), rows)
    r = pr * sw
    if not jac:
        return Block(s, r, ci, limit=lim, scale=_scale(s, lim, rows))
    cols, parts = [], []
    if not s.anchored:
        eR = np.einsum("ni,nij->nj", e, Gr[:, :3, :3])
        parts += [-np.cross(eR, q), eR]
        cols.append(problem.layout.atomic[s.name])
    Jp = np.concatenate([np.cross(e, Xp), -e], axis=1)
    if problem.pattern_fixed:
        parts.append(Jp)
        cols.append(problem.layout.pattern)
        Jl = None
    else:
        Jl = Jp * sw[:, None]
    Jg = (np.concatenate(parts, axis=1) * sw[:, None]) if parts else np.zeros((len(r), 0))
    gcols = np.concatenate(cols) if cols else np.zeros(0, int)
    return Block(s, r, ci, Jg, gcols, Jl, lim, _scale(s, lim, rows))


def _segments(ci):
    if len(ci) == 0:
        return []
    cuts = np.flatnonzero(np.diff(ci)) + 1
    starts, stops = np.r_[0, cuts], np.r_[cuts, len(ci)]
    return list(zip(ci[starts].tolist(), starts.tolist(), stops.tolist()))


def _rot(M, v, segs, transpose=False):
    """Rows v_i -> M[c] @ v_i (or v_i @ M[c] with transpose=True), per collection segment."""
    out = np.empty_like(v)
    for c, a, b in segs:
        out[a:b] = v[a:b] @ (M[c] if transpose else M[c].T)
    return out


def _cross_into(out, a, b, sign=1.0):
    out[:, 0] = sign * (a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1])
    out[:, 1] = sign * (a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2])
    out[:, 2] = sign * (a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0])


def _lidar_block_seg(problem, s, state, G, jac, rows=None):
    """As :func:`_lidar_block`, transforming points per collection segment (no (n, 4, 4) gathers):
    faster when collections hold many points (3D LiDAR clouds)."""
    ci, q, lim = s.ci, s.q, s.is_limit
    off = s.limit_offset
    ray = s.ray
    if rows is not None:
        ci, q, lim, ray = ci[rows], q[rows], lim[rows], ray[rows]
        off = None if off is None else off[rows]
        segs = _segments(ci)
    else:
        segs = s.segs if getattr(s, "segs", None) is not None else _segments(ci)
    R, t = G[:, :3, :3], G[:, :3, 3]
    Xp = _rot(R, q, segs)
    for c, a, b in segs:
        Xp[a:b] += t[c]
    e, o = edge_rows(problem, Xp, lim)
    if off is not None:
        o = o + off
    pr = np.einsum("ni,ni->n", e, Xp) - o
    q, Xp, sw = _beam_weighting(problem, s, pr, lim, q, Xp, ray, lambda: _rot(R, ray, segs), rows)
    r = pr * sw
    if not jac:
        return Block(s, r, ci, limit=lim, scale=_scale(s, lim, rows))
    n = len(r)
    cols, blocks_ = [], []
    Jp = np.empty((n, 6))
    _cross_into(Jp[:, :3], e, Xp)
    Jp[:, 3:] = -e
    Jp *= sw[:, None]
    if not s.anchored:
        Ja = np.empty((n, 6))
        eR = _rot(R, e, segs, transpose=True)      # e_i @ R[c]
        _cross_into(Ja[:, :3], eR, q, -1.0)
        Ja[:, 3:] = eR
        Ja *= sw[:, None]
        blocks_.append(Ja)
        cols.append(problem.layout.atomic[s.name])
    if problem.pattern_fixed:
        blocks_.append(Jp)
        cols.append(problem.layout.pattern)
        Jl = None
    else:
        Jl = Jp
    Jg = (blocks_[0] if len(blocks_) == 1 else np.concatenate(blocks_, axis=1)) if blocks_ else np.zeros((n, 0))
    gcols = np.concatenate(cols) if cols else np.zeros(0, int)
    return Block(s, r, ci, Jg, gcols, Jl, lim, _scale(s, lim, rows))


def reweight(problem, state=None):
    """Update the LiDAR plane rows' range weights at ``state`` (None: reset every weight to 1)."""
    opt = problem.options
    Twb = _pattern_world(problem, state) if state is not None else None
    for s in problem.sensors:
        if s.is_camera:
            continue
        enabled = state is not None and opt.lidar_residual == "plane_weighted"
        if not enabled and not getattr(s, "weighted", False):
            continue  # already unweighted
        G = inv_rigid(Twb) @ s.P @ state.A[s.name] if state is not None else None
        _reweight(s, G, enabled=enabled, min_cos=opt.min_cos_incidence)
        s.weighted = enabled


def evaluate(problem, state, jac=False, moments=None):
    """Residual blocks at ``state``; with Jacobians when ``jac``.

    With ``moments`` (default: when the loss is linear) the LiDAR board points' plane residuals
    come as one :class:`~.moments.MomentBlock` per sensor (exact sums, no per-point rows); the
    limit points stay per point. ``moments=False`` gives every residual explicitly (reports).
    """
    if moments is None:
        moments = problem.options.loss == "linear"
    moments = moments and problem.options.lidar_residual != "range"  # range residuals are per point
    Twb = _pattern_world(problem, state)
    out = []
    for s in problem.sensors:
        if s.is_camera:
            out.append(_cam_block(problem, s, state, Twb, jac))
            continue
        G = inv_rigid(Twb) @ s.P @ state.A[s.name]
        if moments:
            out.append(moment_block(problem, s, G, jac))
            if len(s.limit_rows):
                out.append(_lidar_block(problem, s, state, G, jac, s.limit_rows))
        else:
            out.append(_lidar_block(problem, s, state, G, jac))
    return out


def sum_sq(blocks):
    """{sensor name: (sum of squared normalised residuals, count)} over both block kinds."""
    out = {}
    for b in blocks:
        if isinstance(b, MomentBlock):
            v, n = float(np.sum(b.sum_sq())), float(np.sum(b.n))
        else:
            v, n = float(np.sum(b.r * b.r)), float(len(b.r))
        a = out.get(b.sensor.name, (0.0, 0.0))
        out[b.sensor.name] = (a[0] + v, a[1] + n)
    return out


def exp_increment(delta):
    """(4, 4) ``[R(w) | t]`` from a 6-vector ``[w, t]``."""
    from ..geometry import matrix_from_rotvec
    T = np.eye(4)
    T[:3, :3] = matrix_from_rotvec(delta[:3])
    T[:3, 3] = delta[3:6]
    return T


def _exp_batch(d):
    """(n, 4, 4) from (n, 6) increments (Rodrigues, vectorised)."""
    w, t = d[:, :3], d[:, 3:]
    th = np.linalg.norm(w, axis=1)
    small = th < 1e-12
    k = w / np.where(small, 1.0, th)[:, None]
    K = np.zeros((len(d), 3, 3))
    K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -k[:, 2], k[:, 1], -k[:, 0]
    K = K - np.swapaxes(K, 1, 2)
    s, c = np.sin(th)[:, None, None], (1 - np.cos(th))[:, None, None]
    T = np.tile(np.eye(4), (len(d), 1, 1))
    T[:, :3, :3] += s * K + c * (K @ K)
    T[:, :3, 3] = t
    return T


def apply_step(problem, state, dg, dl):
    """New State after global step ``dg`` (n_global,) and local steps ``dl`` (C, 6) or None."""
    lay = problem.layout
    out = state.copy()
    for name, idx in lay.atomic.items():
        out.A[name] = state.A[name] @ exp_increment(dg[idx])
    for name, idx in lay.intr.items():
        out.K[name] = state.K[name] + dg[idx]
    if lay.pattern is not None:
        out.B = state.B @ exp_increment(dg[lay.pattern])[None]
    elif dl is not None:
        out.B = state.B @ _exp_batch(dl)
    return out
