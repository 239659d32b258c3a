"""Normal equations with the per-collection pattern poses eliminated (Schur complement).

``H = [[Hgg, Hgl], [Hlg, Hll]]`` with ``Hll`` block diagonal (one 6x6 block per collection), so
the reduced system ``S dg = -b`` is only ``n_global`` wide and the local steps follow per block.
"""
from dataclasses import dataclass

import numpy as np

from .moments import MomentBlock, accumulate

LOSSES = ("linear", "huber", "soft_l1")


def rho(s, loss, k, second=False):
    """Robust cost ``rho(s)`` and weight ``rho'(s)`` of squared residuals ``s`` (scipy's definitions);
    with ``second`` also ``rho''(s)``."""
    if loss == "linear":
        out = (s, np.ones_like(s), np.zeros_like(s))
    elif loss == "huber":
        k2 = k * k
        big = s > k2
        rs = np.sqrt(np.where(big, s, 1.0))
        out = (np.where(big, 2 * k * rs - k2, s), np.where(big, k / rs, 1.0), np.where(big, -0.5 * k / (rs * s), 0.0))
    elif loss == "soft_l1":
        z = np.sqrt(1 + s / (k * k))
        out = (2 * k * k * (z - 1), 1.0 / z, -0.5 / (k * k * z ** 3))
    else:
        raise ValueError(f"loss must be one of {LOSSES}, got {loss!r}")
    return out if second else out[:2]


def robust_rows(r, loss, k):
    """Row weights ``w`` and residuals ``r_eff`` for the normal equations of a robust loss.

    ``sum w J^T J`` is the Gauss-Newton model of ``rho`` to second order (``w = rho' + 2 rho'' r^2``,
    floored at a tiny positive value) and ``sum w J^T r_eff = sum rho' J^T r`` its exact gradient
    (Triggs' correction, as scipy's least_squares does). With the plain IRLS weights ``rho'`` a
    residual far beyond the loss's scale keeps a curvature it does not have, and a parameter that
    only such residuals and a weakly determined direction of the good ones share converges slowly.
    """
    s = r * r
    _, d1, d2 = rho(s, loss, k, second=True)
    w = np.maximum(d1 + 2.0 * d2 * s, 1e-12)
    return w, r * (d1 / w)


def cost(blocks, loss="linear", k=1.0):
    """0.5 * sum of rho(r^2) over all blocks (moment blocks: linear loss only)."""
    total = 0.0
    for b in blocks:
        if isinstance(b, MomentBlock):
            total += float(np.sum(b.sum_sq()))
        else:
            total += float(np.sum(rho(b.r * b.r, loss, k)[0]))
    return 0.5 * total


@dataclass
class Normal:
    """Hgg (G, G), gg (G,), Hgl (C, G, 6), Hll (C, 6, 6), gl (C, 6) — gradients are J^T W r."""
    Hgg: np.ndarray
    gg: np.ndarray
    Hgl: np.ndarray
    Hll: np.ndarray
    gl: np.ndarray


def _segments(ci):
    """(collection, start, stop) runs of a sorted collection-index array."""
    if len(ci) == 0:
        return []
    cuts = np.flatnonzero(np.diff(ci)) + 1
    starts = np.r_[0, cuts]
    stops = np.r_[cuts, len(ci)]
    return list(zip(ci[starts].tolist(), starts.tolist(), stops.tolist()))


def build(blocks, n_global, n_local, loss="linear", k=1.0, second_order=False):
    """Accumulate the (robustly weighted) normal equations of residual blocks.

    A robust loss weights the rows with ``rho'`` (iteratively reweighted least squares: every step
    decreases the cost, but slowly near the end), or with ``second_order`` by :func:`robust_rows`.
    """
    G, C = n_global, n_local
    Hgg, gg = np.zeros((G, G)), np.zeros(G)
    Hgl, Hll, gl = np.zeros((C, G, 6)), np.zeros((C, 6, 6)), np.zeros((C, 6))
    for b in blocks:
        if isinstance(b, MomentBlock):
            accumulate(b, Hgg, gg, Hgl, Hll, gl)
            continue
        if loss == "linear":
            w, r = None, b.r
        elif second_order:
            w, r = robust_rows(b.r, loss, k)
        else:
            w, r = rho(b.r * b.r, loss, k)[1], b.r
        kg = len(b.gcols)
        if kg:
            Jw = b.Jg * w[:, None] if w is not None else b.Jg
            Hgg[np.ix_(b.gcols, b.gcols)] += Jw.T @ b.Jg
            gg[b.gcols] += Jw.T @ r
        if b.Jl is None:
            continue
        R = np.concatenate([b.Jl, r[:, None]], axis=1)          # (m, 7)
        Jgw = (b.Jg * w[:, None]) if (w is not None and kg) else b.Jg
        Rw = R * w[:, None] if w is not None else R
        for c, i0, i1 in _segments(b.ci):
            if kg:
                Hgl[c][b.gcols] += Jgw[i0:i1].T @ R[i0:i1, :6]
            Z = Rw[i0:i1, :6].T @ R[i0:i1]                         # (6, 7): J_l^T [J_l, r]
            Hll[c] += Z[:, :6]
            gl[c] += Z[:, 6]
    return Normal(Hgg, gg, Hgl, Hll, gl)


def _inv_blocks(H, rcond=1e-12):
    """Pseudo-inverse of every 6x6 block (symmetric PSD), exact on the observed subspace."""
    vals, vecs = np.linalg.eigh(H)
    tol = rcond * np.maximum(vals[:, -1:], 1e-300)
    inv = np.where(vals > tol, 1.0 / np.where(vals > tol, vals, 1.0), 0.0)
    return np.einsum("cij,cj,ckj->cik", vecs, inv, vecs), (vals > tol).sum(axis=1)


def reduced(ne, lam=0.0):
    """Schur complement ``S``, right-hand side ``b`` and the damped block inverses.

    Marquardt damping: every diagonal entry multiplied by ``1 + lam`` (plus a tiny floor).
    Returns (S, b, Hll_inv, local_rank) with ``local_rank`` (C,) the rank of each pattern block.
    """
    Hgg = ne.Hgg.copy()
    Hll = ne.Hll.copy()
    if lam > 0:
        dg = np.diag(Hgg)
        Hgg[np.diag_indices_from(Hgg)] += lam * dg + 1e-12 * lam
        idx = np.arange(6)
        Hll[:, idx, idx] += lam * Hll[:, idx, idx] + 1e-12 * lam
    Hinv, rank = _inv_blocks(Hll)
    E = ne.Hgl @ Hinv                               # (C, G, 6)
    S = Hgg - np.einsum("cij,ckj->ik", E, ne.Hgl)
    b = ne.gg - np.einsum("cij,cj->i", E, ne.gl)
    return S, b, Hinv, rank


def solve_step(ne, lam):
    """LM step ``(dg, dl)`` minimising the damped quadratic model."""
    S, b, Hinv, _ = reduced(ne, lam)
    G = len(b)
    if G:
        try:
            dg = -np.linalg.solve(S, b)
        except np.linalg.LinAlgError:
            dg = -np.linalg.lstsq(S, b, rcond=None)[0]
    else:
        dg = np.zeros(0)
    dl = -np.einsum("cij,cj->ci", Hinv, ne.gl + np.einsum("cgi,g->ci", ne.Hgl, dg)) if len(ne.gl) else None
    return dg, dl
