"""Observability (gauge) check and the covariance of the estimate from (J^T J)^-1.

Both work on the Schur complement ``S`` of the global parameters, with the per-collection pattern
poses marginalised out (pseudo-inverse on each pattern block, exact because a direction of a
pattern pose that no residual sees is also invisible to the global parameters).
"""
import numpy as np

from . import normal
from ..errors import UnobservableError
from .residuals import sum_sq

RCOND = 1e-10


def _scaled(S):
    d = np.sqrt(np.maximum(np.diag(S), 0.0))
    safe = np.where(d > 0, d, 1.0)
    return S / np.outer(safe, safe), d


def null_directions(problem, S, rcond=RCOND):
    """Unobservable directions of the global parameters.

    Returns
    -------
    list of (str, list of str)
        For every null direction, the parameter block(s) and axes involved, e.g.
        ``[("lidar2d", ["tz", "rx", "ry"])]``.
    """
    names = problem.layout.names
    if not len(S):
        return []
    Sn, d = _scaled(S)
    out = []
    zero = np.flatnonzero(d == 0)
    for i in zero:
        out.append((names[i][0], [names[i][1]]))
    live = np.flatnonzero(d > 0)
    if len(live):
        vals, vecs = np.linalg.eigh(Sn[np.ix_(live, live)])
        for j in np.flatnonzero(vals < rcond * max(vals[-1], 1e-300)):
            v = np.abs(vecs[:, j])
            groups = {}
            for i in np.flatnonzero(v > 0.25 * v.max()):
                block, axis = names[live[i]]
                groups.setdefault(block, []).append(axis)
            out.extend(groups.items())
    return out


def check_observability(problem, ne):
    """Raise UnobservableError naming the sensors / axes that the data cannot determine."""
    S = normal.reduced(ne, 0.0)[0]
    dirs = null_directions(problem, S)
    if dirs:
        merged = {}
        for block, axes in dirs:
            merged.setdefault(block, set()).update(axes)
        what = "; ".join(f"{b}: {', '.join(sorted(a))}" for b, a in merged.items())
        hint = ("" if problem.anchored_sensor else
                " No sensor is anchored: set calibration_config.anchored_sensor to fix the gauge.")
        raise UnobservableError(f"the problem is not fully constrained; unobservable: {what}.{hint} "
                                "Add collections with more varied poses, deselect the sensor, or anchor it.",
                                list(merged.items()))


def covariance(problem, blocks, loss="linear", k=1.0):
    """Covariance of the global parameters, scaled by the residual variance.

    Returns
    -------
    cov : ndarray, shape (G, G)
        In the local increment coordinates (rad, m, intrinsics units).
    sigma2 : float
        Residual variance factor ``sum(r^2) / (m - p)`` of the normalised residuals (~1 when the
        noise sigmas are right).
    """
    lay = problem.layout
    ne = normal.build(blocks, lay.n_global, lay.n_local, loss, k)
    S, _, _, rank = normal.reduced(ne, 0.0)
    m = sum(n for _, n in sum_sq(blocks).values())
    p = lay.n_global + int(np.sum(rank))
    sigma2 = 2.0 * normal.cost(blocks, loss, k) / max(m - p, 1)
    if not len(S):
        return np.zeros((0, 0)), sigma2
    Sn, d = _scaled(S)
    safe = np.where(d > 0, d, 1.0)
    cov = np.linalg.pinv(Sn, rcond=RCOND, hermitian=True) / np.outer(safe, safe)
    return cov * sigma2, sigma2


def transform_sigmas(problem, cov):
    """{sensor: (sigma_translation_m, sigma_rotation_rad, per-axis (6,))} for the atomic transforms.

    The scalar sigmas are ``sqrt(trace)`` of the 3x3 blocks: the RMS of the translation /
    rotation error norm expected from the noise.
    """
    out = {}
    for name, idx in problem.layout.atomic.items():
        c = cov[np.ix_(idx, idx)]
        out[name] = (float(np.sqrt(max(np.trace(c[3:, 3:]), 0.0))), float(np.sqrt(max(np.trace(c[:3, :3]), 0.0))),
                     np.sqrt(np.maximum(np.diag(c), 0.0)))
    return out
