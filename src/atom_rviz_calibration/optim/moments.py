"""Point-to-plane residuals of LiDAR board points summarised by per-view point moments.

Within one view (collection x pattern) every board point ``q`` (data frame, fixed) gives the residual
``r = n . q + c`` and Jacobian rows that are *linear* in ``[q - q_mean; 1]``. So the sums the
normal equations need (``sum J^T J``, ``sum J^T r``, ``sum r^2``) follow exactly from the 4x4
central second-moment matrix of the points, computed once: the cost of a Gauss-Newton iteration
no longer grows with the number of LiDAR points. Exact for the linear loss (robust losses use the
per-point path).
"""
from dataclasses import dataclass

import numpy as np


@dataclass
class MomentBlock:
    """Plane residuals of one sensor, per view ``ci`` (Cs,):

    ``Lg`` (Cs, kg, 4), ``Ll`` (Cs, 6, 4) or None, ``g`` (Cs, 4): rows ``J = L @ h`` and ``r = g . h``
    with ``h = [q - q_mean; 1]``; ``mom`` (Cs, 4, 4) = ``sum h h^T``; ``n`` (Cs,) point counts."""
    sensor: object
    ci: np.ndarray
    g: np.ndarray
    mom: np.ndarray
    n: np.ndarray
    Lg: np.ndarray = None
    gcols: np.ndarray = None
    Ll: np.ndarray = None

    def sum_sq(self):
        """sum of r^2, per view (Cs,)."""
        return np.einsum("ci,cij,cj->c", self.g, self.mom, self.g)


def plane_moments(ci, q, w=None):
    """Per-view (views (Cs,), means (Cs, 3), moments (Cs, 4, 4) ``sum w h h^T``, counts (Cs,)).

    ``ci`` sorted (n,) view indices, ``q`` (n, 3) board points in the data frame, metres, ``w``
    (n,) their weights (default 1).
    """
    if len(ci) == 0:
        return np.zeros(0, int), np.zeros((0, 3)), np.zeros((0, 4, 4)), np.zeros(0)
    cuts = np.flatnonzero(np.diff(ci)) + 1
    starts, stops = np.r_[0, cuts], np.r_[cuts, len(ci)]
    cols, means, moms, counts = ci[starts], [], [], stops - starts
    for a, b in zip(starts, stops):
        qm = q[a:b].mean(axis=0)
        h = np.column_stack([q[a:b] - qm, np.ones(b - a)])
        means.append(qm)
        moms.append(h.T @ (h if w is None else h * w[a:b, None]))
    return cols, np.array(means), np.array(moms), counts.astype(float)


def reweight(s, G, enabled=True, min_cos=0.25):
    """Set the plane rows' weights ``base_w / cos(incidence)^2`` at the pattern poses ``G`` (V, 4, 4)
    (data frame -> pattern, per view; ``enabled=False``: ``base_w``) and recompute the weighted moments.

    Range noise acts along the beam, so a board point's distance to the plane has the standard
    deviation ``sigma * cos(incidence)``; dividing by it makes the plane residual a range error
    (maximum likelihood, the weights frozen within an iteration). ``cos`` is clamped at ``min_cos``.
    """
    rows = s.plane_rows
    if enabled:
        nrm = G[s.ci[rows], 2, :3]                        # board normal in the data frame
        cos = np.abs(np.einsum("ni,ni->n", s.ray[rows], nrm))
        w = s.base_w[rows] / np.maximum(cos, min_cos) ** 2
    else:
        w = s.base_w[rows].copy()
    s.w[rows] = w
    h, ci = s.plane_h, s.ci[rows]
    if not len(ci):
        return
    cuts = np.flatnonzero(np.diff(ci)) + 1
    wh = h * w[:, None]
    s.mom = np.array([h[a:b].T @ wh[a:b] for a, b in zip(np.r_[0, cuts], np.r_[cuts, len(ci)])])


def _skew_batch(v):
    K = np.zeros(v.shape[:-1] + (3, 3))
    K[..., 0, 1], K[..., 0, 2], K[..., 1, 2] = -v[..., 2], v[..., 1], -v[..., 0]
    return K - np.swapaxes(K, -1, -2)


def moment_block(problem, s, state, G, jac, maps=None):
    """MomentBlock of sensor ``s`` given ``G`` (V, 4, 4) = data frame -> pattern per view.

    Rows are those of a right twist of the sensor's pose (``La``) and of the pattern's pose
    (``Lp``), carried to the global columns by ``maps`` (see :mod:`.residuals`)."""
    ci, qm = s.mom_ci, s.mom_mean
    Gc = G[ci]
    R, t = Gc[:, :3, :3], Gc[:, :3, 3]
    nrm = R[:, 2, :]                                   # board normal, in the data frame
    Xm = np.einsum("cij,cj->ci", R, qm) + t            # mean point in the pattern frame
    g = np.column_stack([nrm, Xm[:, 2]]) / s.sigma
    blk = MomentBlock(s, ci, g, s.mom, s.mom_n)
    if not jac:
        return blk
    C = len(ci)
    e3 = np.zeros((C, 3))
    e3[:, 2] = 1.0
    L12 = np.zeros((C, 12, 4))
    L12[:, :3, :3] = -_skew_batch(nrm)
    L12[:, :3, 3] = -np.cross(nrm, qm)
    L12[:, 3:6, 3] = nrm
    L12[:, 6:9, :3] = _skew_batch(e3) @ R
    L12[:, 6:9, 3] = np.cross(e3, Xm)
    L12[:, 9:, 3] = -e3
    L12 /= s.sigma
    D, gcols = maps.for_sensor(problem, s, state)
    blk.Lg = np.einsum("cku,ckj->cuj", D[ci], L12)
    blk.gcols = gcols.astype(int)
    if maps.local is not None:
        blk.Ll = L12[:, 6:] * maps.local[ci][:, None, None]
    return blk


def accumulate(blk, Hgg, gg, Hgl, Hll, gl):
    """Add a MomentBlock's exact contributions to the normal equations (in place)."""
    A = blk.Lg @ blk.mom                               # (Cs, kg, 4)
    if len(blk.gcols):
        Hgg[np.ix_(blk.gcols, blk.gcols)] += np.einsum("cik,cjk->ij", A, blk.Lg)
        gg[blk.gcols] += np.einsum("cik,ck->i", A, blk.g)
    if blk.Ll is None:
        return
    B = blk.Ll @ blk.mom                               # (Cs, 6, 4)
    if len(blk.gcols):
        Hgl[blk.ci[:, None], blk.gcols[None, :]] += np.einsum("cik,cjk->cij", A, blk.Ll)
    Hll[blk.ci] += np.einsum("cik,cjk->cij", B, blk.Ll)
    gl[blk.ci] += np.einsum("cik,ck->ci", B, blk.g)
