"""The ATOM-style solve, for benchmarking: scipy ``least_squares`` (trf) with 2-point finite
differences over the whole parameter vector (``jac_sparsity`` given), global rotation-vector +
translation parameters, and every modality's residuals divided by its mean initial residual
(ATOM's normaliser), with ATOM calibrate's tolerances. It reuses this package's vectorised
residual functions, so it is, if anything, faster than ATOM itself.
"""
import time

import numpy as np
from scipy.optimize import least_squares
from scipy.sparse import csr_matrix, lil_matrix

from ..geometry import matrix_from_rotvec, matrix_from_rotvec_trans, rotvec_trans_from_matrix, skew
from .residuals import apply_step, evaluate, reweight, units


def _poses(problem, state):
    """The pattern poses the baseline estimates: one per view, or the one of a fixed pattern."""
    return state.B[:1] if problem.pattern_fixed else state.B


def _x_from_state(problem, state):
    if problem.joints or problem.tfs or len(problem.patterns) > 1 or any(p.anchored for p in problem.patterns):
        raise NotImplementedError("the ATOM-style baseline solves sensors and one pattern only")
    x = []
    for s in problem.sensors:
        if not s.anchored:
            x += list(np.concatenate(rotvec_trans_from_matrix(state.A[s.name])))
    for name in problem.layout.intr:
        x += list(state.K[name])
    for B in _poses(problem, state):
        x += list(np.concatenate(rotvec_trans_from_matrix(B)))
    return np.array(x)


def _state_from_x(problem, x, template):
    st, i = template.copy(), 0
    for s in problem.sensors:
        if not s.anchored:
            st.A[s.name] = matrix_from_rotvec_trans(x[i:i + 3], x[i + 3:i + 6])
            i += 6
    for name, idx in problem.layout.intr.items():
        st.K[name] = x[i:i + len(idx)].copy()
        i += len(idx)
    B = np.array([matrix_from_rotvec_trans(x[i + 6 * k:i + 6 * k + 3], x[i + 6 * k + 3:i + 6 * k + 6])
                  for k in range(len(_poses(problem, template)))])
    st.B = np.repeat(B, len(template.B), axis=0) if problem.pattern_fixed else B
    return st


def _sparsity(problem, blocks, n_x):
    rows = sum(len(b.r) for b in blocks)
    S = lil_matrix((rows, n_x), dtype=int)
    col, sensor_cols = 0, {}
    for s in problem.sensors:
        if not s.anchored:
            sensor_cols[s.name] = list(range(col, col + 6))
            col += 6
    for name, idx in problem.layout.intr.items():
        sensor_cols.setdefault(name, []).extend(range(col, col + len(idx)))
        col += len(idx)
    r0 = 0
    for b in blocks:
        n = len(b.r)
        rr = np.arange(r0, r0 + n)
        for c in sensor_cols.get(b.sensor.name, []):
            S[rr, c] = 1
        pc = col + 6 * (np.zeros(n, int) if problem.pattern_fixed else b.ci)
        for k in range(6):
            S[rr, pc + k] = 1
        r0 += n
    return S.tocsr()


def solve_atom_style(problem, state0, ftol=1e-5, xtol=1e-5, gtol=1e-5, diff_step=1e-4, max_nfev=None):
    """Returns ``(State, info dict)`` with ``elapsed`` seconds, ``nfev``, ``status`` and ``message``."""
    t0 = time.monotonic()
    problem.options.lidar_residual = "plane"  # ATOM: plain point-to-plane distances
    reweight(problem, None)
    x0 = _x_from_state(problem, state0)
    blocks0 = evaluate(problem, state0, moments=False)
    norm = {}
    for b in blocks0:  # ATOM: each modality normalised by its mean initial residual (in its units)
        norm.setdefault(b.sensor.modality, []).append(np.abs(units(b)))
    norm = {m: max(float(np.mean(np.concatenate(v))), 1e-12) for m, v in norm.items()}

    def fun(x):
        bl = evaluate(problem, _state_from_x(problem, x, state0), moments=False)
        return np.concatenate([units(b) / norm[b.sensor.modality] for b in bl])

    sp = _sparsity(problem, blocks0, len(x0))
    res = least_squares(fun, x0, jac="2-point", jac_sparsity=sp, method="trf", x_scale="jac", ftol=ftol, xtol=xtol,
                        gtol=gtol, diff_step=diff_step, max_nfev=max_nfev)
    info = {"elapsed": time.monotonic() - t0, "nfev": int(res.nfev), "njev": int(res.njev or 0),
            "status": int(res.status), "message": res.message, "normalisers": norm}
    return _state_from_x(problem, res.x, state0), info


__all__ = ["solve_atom_style", "solve_scipy_analytic"]


def _right_jacobian(w):
    """SO(3) right Jacobian (3, 3): Exp(w + dw) ~= Exp(w) Exp(Jr(w) dw)."""
    th = np.linalg.norm(w)
    K = skew(w)
    if th < 1e-8:
        return np.eye(3) - 0.5 * K
    return np.eye(3) - (1 - np.cos(th)) / th ** 2 * K + (th - np.sin(th)) / th ** 3 * (K @ K)


def _maps(x6):
    """(Jr (k, 3, 3), R^T (k, 3, 3)) for increments (k, 6): local -> parameter derivative maps."""
    return (np.array([_right_jacobian(w) for w in x6[:, :3]]),
            np.array([matrix_from_rotvec(w).T for w in x6[:, :3]]))


def solve_scipy_analytic(problem, state0, ftol=1e-10, xtol=1e-10, gtol=1e-10):
    """scipy ``least_squares`` (trf, lsmr) with this package's analytic Jacobian as a sparse matrix.

    Parameters are increments ``x`` on ``state0`` (``A = A0 [R(w) | t]``), so the local
    Jacobians are mapped with the SO(3) right Jacobian. For comparing solvers (bench only).
    """
    t0 = time.monotonic()
    reweight(problem, None)  # a fixed objective (the problem's residuals, no IRLS weights)
    lay = problem.layout
    G, C = lay.n_global, lay.n_local
    six = [idx for idx in list(lay.atomic.values()) + [lay.pattern] if idx is not None]

    def state_of(x):
        return apply_step(problem, state0, x[:G], x[G:].reshape(C, 6) if C else None)

    def fun(x):
        return np.concatenate([b.r for b in evaluate(problem, state_of(x), moments=False)])

    def jac(x):
        blocks = evaluate(problem, state_of(x), jac=True, moments=False)
        Mg = np.eye(G)
        if six:
            Jr, Rt = _maps(np.array([x[idx] for idx in six]))
            for k, idx in enumerate(six):
                Mg[np.ix_(idx[:3], idx[:3])], Mg[np.ix_(idx[3:], idx[3:])] = Jr[k], Rt[k]
        Jrl, Rtl = _maps(x[G:].reshape(C, 6)) if C else (None, None)
        rows, cols, vals, r0 = [], [], [], 0
        for b in blocks:
            m = len(b.r)
            Jg = b.Jg @ Mg[np.ix_(b.gcols, b.gcols)]
            rows.append(np.repeat(np.arange(r0, r0 + m), len(b.gcols)))
            cols.append(np.tile(b.gcols, m))
            vals.append(Jg.ravel())
            if b.Jl is not None:
                Jl = np.concatenate([np.einsum("ni,nij->nj", b.Jl[:, :3], Jrl[b.ci]),
                                     np.einsum("ni,nij->nj", b.Jl[:, 3:], Rtl[b.ci])], axis=1)
                rows.append(np.repeat(np.arange(r0, r0 + m), 6))
                cols.append((G + 6 * b.ci[:, None] + np.arange(6)).ravel())
                vals.append(Jl.ravel())
            r0 += m
        return csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(r0, G + 6 * C))

    res = least_squares(fun, np.zeros(G + 6 * C), jac=jac, method="trf", tr_solver="lsmr", x_scale="jac",
                        ftol=ftol, xtol=xtol, gtol=gtol)
    info = {"elapsed": time.monotonic() - t0, "nfev": int(res.nfev), "njev": int(res.njev or 0),
            "status": int(res.status), "message": res.message}
    return state_of(res.x), info
