"""Residuals and their analytic Jacobians, vectorised over all measurements of a sensor.

Every residual is a function of the sensor's pose ``T_world_data`` and of the pattern's pose
``T_world_pattern`` in its view. Its Jacobian is computed with respect to a right twist of each
(``J_s``, ``J_p``: 6 columns each, ``[w, t]``), and carried to the parameters through the chains'
maps (:meth:`.chains.Chain.jacobian_map`; a view's pattern pose ``B`` is the last factor of its
pattern chain, whose right twist is ``J_p`` itself). Parametrisation: see :mod:`.state`.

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
from .joints import adjoint_inv
from .lidar_rows import lidar_block, map_rows, segments  # noqa: F401 (segments re-exported)
from .moments import MomentBlock, moment_block
from .moments import reweight as _reweight
from .state import Layout, State, apply_step, exp_batch, exp_increment  # noqa: F401 (re-exported)


@dataclass
class Block:
    """Residuals of one sensor. ``Jg`` columns are ``gcols`` of the global vector; ``Jl`` (m, 6) is
    w.r.t. the pattern pose of view ``ci`` (None when no pattern has per-view poses; zero rows for
    the views of fixed or anchored patterns)."""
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


def pattern_world(problem, state):
    """``T_world_pattern`` of every view, (V, 4, 4)."""
    vc, vp = problem.view_collection, problem.view_pattern
    Twpp = np.zeros((len(vc), 4, 4))
    for k, p in enumerate(problem.patterns):
        rows = vp == k
        if rows.any():
            Twpp[rows] = p.chain.evaluate(state, problem)[vc[rows]]
    return Twpp @ state.B


class Maps:
    """What every block's Jacobian needs at one state: the pattern side's map per view
    (``Dp`` (V, 6, kP) over the columns ``pcols``) and the local-view mask."""

    def __init__(self, problem, state):
        lay, vc, vp = problem.layout, problem.view_collection, problem.view_pattern
        parts, cols = [], []
        for k, p in enumerate(problem.patterns):
            D, c = p.chain.jacobian_map(state, problem)
            Dv = np.zeros((len(vc), 6, D.shape[2]))
            rows = np.flatnonzero(vp == k)
            Dv[rows] = adjoint_inv(state.B[rows]) @ D[vc[rows]]   # parent-link twist -> pattern twist
            parts.append(Dv)
            cols.append(c)
            if p.name in lay.patterns:                                 # a fixed pattern's own pose
                E = np.zeros((len(vc), 6, 6))
                E[rows] = np.eye(6)
                parts.append(E)
                cols.append(lay.patterns[p.name])
        self.Dp = np.concatenate(parts, axis=2) if parts else np.zeros((len(vc), 6, 0))
        self.pcols = np.concatenate(cols).astype(int) if cols else np.zeros(0, int)
        self.local = lay.local_views if lay.n_local else None
        self._cache = {}

    def local_rows(self, J6, ci):
        """The local (per-view pattern pose) Jacobian rows: ``J6`` where the view has a local
        block, zero elsewhere; None when no view has one."""
        if self.local is None:
            return None
        return np.ascontiguousarray(J6) if self.local.all() else J6 * self.local[ci][:, None]

    def for_sensor(self, problem, s, state):
        """``(D (V, 12, U), gcols (U,))``: rows ``[J_s, J_p] @ D[view]`` are the Jacobian w.r.t. the
        global columns ``gcols`` (sensor chain and pattern side merged, no column twice)."""
        if s.name not in self._cache:
            self._cache[s.name] = self._for_sensor(problem, s, state)
        return self._cache[s.name]

    def _for_sensor(self, problem, s, state):
        Ds, scols = s.chain.jacobian_map(state, problem)
        allc = np.r_[scols, self.pcols].astype(int)
        gcols, inv = np.unique(allc, return_inverse=True)
        V = len(problem.views)
        D = np.zeros((V, 12, len(gcols)))
        Dsv = Ds[problem.view_collection]
        for k in range(len(scols)):
            D[:, :6, inv[k]] += Dsv[:, :, k]
        for k in range(len(self.pcols)):
            D[:, 6:, inv[len(scols) + k]] += self.Dp[:, :, k]
        return D, gcols


def _cam_block(problem, s, state, Tws, Twp, jac, maps):
    vc = problem.view_collection
    M = inv_rigid(Tws[vc]) @ Twp                       # pattern -> camera, per view
    ci, X = s.ci, s.X
    Mr = M[ci]
    x = np.einsum("nij,nj->ni", Mr[:, :3, :3], X) + Mr[:, :3, 3]
    vec = state.K.get(s.name, s.intrinsics)
    if not jac:
        uv = cam.project(x, s.model, vec)
        return Block(s, ((uv - s.uv) / s.sigma).ravel(), np.repeat(ci, 2))
    uv, Jx, Jk = cam.project(x, s.model, vec, jacobian=True)
    JM = Jx @ Mr[:, :3, :3]
    J12 = np.concatenate([np.cross(Jx, x[:, None, :]), -Jx, -np.cross(JM, X[:, None, :]), JM], axis=2)
    m = 2 * len(ci)
    J12 = J12.reshape(m, 12) / s.sigma
    rci = np.repeat(ci, 2)
    D, gcols = maps.for_sensor(problem, s, state)
    Jg = map_rows(J12, rci, D)
    if s.name in problem.layout.intr:
        Jg = np.concatenate([Jg, Jk.reshape(m, -1) / s.sigma], axis=1)
        gcols = np.r_[gcols, problem.layout.intr[s.name]]
    Jl = maps.local_rows(J12[:, 6:], rci)
    return Block(s, ((uv - s.uv) / s.sigma).ravel(), rci, Jg, gcols.astype(int), Jl)


def reweight(problem, state=None):
    """Update the LiDAR plane rows' range weights at ``state`` (None: reset every weight to 1)."""
    opt = problem.options
    Twp = pattern_world(problem, state) if state is not None else None
    for s in problem.sensors:
        if s.is_camera:
            continue
        enabled = state is not None and opt.lidar_residual == "plane_weighted"
        if not enabled and not getattr(s, "weighted", False):
            continue  # already unweighted
        G = inv_rigid(Twp) @ s.chain.evaluate(state, problem)[problem.view_collection] if state is not None else None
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
    Twp = pattern_world(problem, state)
    maps = Maps(problem, state) if jac else None
    out = []
    for s in problem.sensors:
        Tws = s.chain.evaluate(state, problem)
        if s.is_camera:
            out.append(_cam_block(problem, s, state, Tws, Twp, jac, maps))
            continue
        G = inv_rigid(Twp) @ Tws[problem.view_collection]      # data frame -> pattern, per view
        if moments:
            out.append(moment_block(problem, s, state, G, jac, maps))
            if len(s.limit_rows):
                out.append(lidar_block(problem, s, state, G, jac, maps, Block, s.limit_rows))
        else:
            out.append(lidar_block(problem, s, state, G, jac, maps, Block))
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
