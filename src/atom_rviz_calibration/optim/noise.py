"""Each sensor's measurement noise estimated from its residuals (variance components).

The residuals of sensor ``k`` are divided by its noise sigma ``sigma_k``. At the optimum, the
expected sum of its squared normalised residuals is its *redundancy* ``m_k - tr(H^-1 H_k)``
(``m_k`` residuals minus its share of the parameters; the shares of all sensors add up to the
number of parameters), so ``sigma_k^2 <- sigma_k^2 * r_k^T r_k / redundancy_k`` is the
variance-component estimate (Förstner). Iterated with re-solves it converges in a few rounds.

A LiDAR's (or depth camera's) limit points are a component of their own ("limit"; the board
points and the camera corners are "main"). A robust counterpart of the main estimate, the median
over the sensor's detections of their RMS times ``sqrt(m_k / redundancy_k)``, is not moved by a
few gross detections; it is the noise that judges them (:mod:`.verdict`). Pure numpy.
"""
import numpy as np

from . import normal
from .moments import MomentBlock
from .uncertainty import RCOND, _scaled

MIN_REDUNDANCY = 10.0  # below this a sensor's estimate is too uncertain to replace its configured sigma


def _split(b, rows):
    """The rows ``rows`` (bool mask) of a per-residual block, as a block."""
    pick = (lambda a: None if a is None else a[rows])
    return type(b)(b.sensor, b.r[rows], b.ci[rows], pick(b.Jg), b.gcols, pick(b.Jl), pick(b.limit), pick(b.scale))


def _kinds(b):
    """[(kind, rows)] of a block: ``rows`` a bool mask, or None for all of them."""
    lim = None if isinstance(b, MomentBlock) else getattr(b, "limit", None)
    if lim is None or not lim.any():
        return [("main", None)]
    if lim.all():
        return [("limit", None)]
    return [("main", ~lim), ("limit", lim)]


def components(blocks):
    """{(sensor, kind): [blocks]}: every sensor's residuals split into its noise components, ``kind``
    "main" (corners; LiDAR / depth board points) and "limit" (LiDAR / depth limit points)."""
    out = {}
    for b in blocks:
        for kind, rows in _kinds(b):
            out.setdefault((b.sensor.name, kind), []).append(b if rows is None else _split(b, rows))
    return out


def _count(bl):
    return sum(float(np.sum(b.n)) if isinstance(b, MomentBlock) else float(len(b.r)) for b in bl)


def _normals(blocks, G, C, loss, k):
    """{(sensor, kind): Normal} and {(sensor, kind): residual count}. A block's main rows are its
    whole normal equations minus those of its (few) limit rows, so the big LiDAR blocks are not copied."""
    parts, counts = {}, {}

    def add(key, ne, n):
        if key in parts:
            for f in ("Hgg", "gg", "Hgl", "Hll", "gl"):
                setattr(parts[key], f, getattr(parts[key], f) + getattr(ne, f))
        else:
            parts[key] = ne
        counts[key] = counts.get(key, 0.0) + n
    for b in blocks:
        name, kinds = b.sensor.name, _kinds(b)
        whole = normal.build([b], G, C, loss, k)
        if len(kinds) == 1:
            add((name, kinds[0][0]), whole, _count([b]))
            continue
        lim = _split(b, kinds[1][1])
        ne_lim = normal.build([lim], G, C, loss, k)
        add((name, "limit"), ne_lim, float(len(lim.r)))
        add((name, "main"), normal.Normal(*(getattr(whole, f) - getattr(ne_lim, f)
                                            for f in ("Hgg", "gg", "Hgl", "Hll", "gl"))), float(len(b.r) - len(lim.r)))
    return parts, counts


def redundancy(problem, blocks, loss="linear", k=1.0):
    """{(sensor, kind): redundancy} — residual count minus the component's share of the parameters.

    Parameters
    ----------
    blocks : list
        Residual blocks with Jacobians (``evaluate(..., jac=True)``) at the estimate.

    Notes
    -----
    With the pattern poses eliminated (``S`` the Schur complement, ``E_c = H_gl,c H_ll,c^-1``),
    ``tr(H^-1 H_k) = tr(S^-1 H_gg^k) - 2 sum_c tr(S^-1 E_c H_gl,c^k^T)
    + sum_c tr((H_ll,c^-1 + E_c^T S^-1 E_c) H_ll,c^k)``.
    """
    lay = problem.layout
    G, C = lay.n_global, lay.n_local
    parts, counts = _normals(blocks, G, C, loss, k)
    tot = normal.Normal(*(sum(getattr(ne, f) for ne in parts.values()) for f in ("Hgg", "gg", "Hgl", "Hll", "gl")))
    S, _, Hinv, _ = normal.reduced(tot, 0.0)
    if G:
        Sn, d = _scaled(S)
        safe = np.where(d > 0, d, 1.0)
        Sinv = np.linalg.pinv(Sn, rcond=RCOND, hermitian=True) / np.outer(safe, safe)
    else:
        Sinv = np.zeros((0, 0))
    if C:
        E = tot.Hgl @ Hinv                                   # (C, G, 6)
        F = np.matmul(Sinv, E)                               # S^-1 E_c
        D = Hinv + np.matmul(np.swapaxes(E, 1, 2), F)        # (C, 6, 6)
    out = {}
    for key, ne in parts.items():
        share = float(np.sum(Sinv * ne.Hgg))
        if C:
            share += -2.0 * float(np.sum(F * ne.Hgl)) + float(np.sum(D * np.swapaxes(ne.Hll, 1, 2)))
        out[key] = counts[key] - share
    return out


def weighted_sum_sq(blocks, loss="linear", k=1.0):
    """{(sensor, kind): sum of rho'(r^2) r^2} of the residuals divided by the component's sigma
    (``sum r^2`` for the linear loss). The limit points' ``limit_factor`` (which only says how many
    of them count as independent) is taken out again."""
    out = {}
    for b in blocks:
        if isinstance(b, MomentBlock):
            key = (b.sensor.name, "main")
            out[key] = out.get(key, 0.0) + float(np.sum(b.sum_sq()))
            continue
        s = b.r * b.r
        w = s if loss == "linear" else normal.rho(s, loss, k)[1] * s
        for kind, rows in _kinds(b):
            v = w if rows is None else w[rows]
            if kind == "limit":
                f = b.scale if rows is None else b.scale[rows]
                v = v * (f * b.sensor.sigma / b.sensor.sigma_limit) ** 2
            key = (b.sensor.name, kind)
            out[key] = out.get(key, 0.0) + float(np.sum(v))
    return out


def estimated_sigmas(problem, blocks, red, loss="linear", k=1.0):
    """{(sensor, kind): variance-component sigma (sensor units), or None when its redundancy is too
    small}; ``kind`` "main" scales ``sensor.sigma``, "limit" ``sensor.sigma_limit``."""
    ss = weighted_sum_sq(blocks, loss, k)
    out = {}
    for s in problem.sensors:
        for kind, sigma in (("main", s.sigma), ("limit", s.sigma_limit)):
            if (s.name, kind) not in ss:
                continue
            r = red.get((s.name, kind), 0.0)
            out[(s.name, kind)] = float(sigma * np.sqrt(ss[(s.name, kind)] / r)) if r >= MIN_REDUNDANCY else None
    return out


def robust_sigmas(problem, point_blocks, red):
    """{sensor: median over its detections of their RMS * sqrt(m / redundancy), sensor units, or
    None} of the sensors' main component (corners; board points).

    A typical detection's RMS: neither a few gross detections nor views that are merely noisier
    than others (real photographs differ in blur and angle) move it much. ``point_blocks`` are
    per-residual blocks (``evaluate(..., moments=False)``).
    """
    per, count = {}, {}
    for b in point_blocks:
        rows = dict(_kinds(b)).get("main", False)
        if rows is False or isinstance(b, MomentBlock):
            continue
        r, ci = (b.r, b.ci) if rows is None else (b.r[rows], b.ci[rows])
        if not len(r):
            continue
        starts = np.r_[0, np.flatnonzero(np.diff(ci)) + 1]
        name = b.sensor.name
        per.setdefault(name, []).extend(np.sqrt(np.add.reduceat(r * r, starts) / np.diff(np.r_[starts, len(r)])))
        count[name] = count.get(name, 0) + len(r)
    out = {}
    for s in problem.sensors:
        r = red.get((s.name, "main"), 0.0)
        if not per.get(s.name) or r < MIN_REDUNDANCY:
            out[s.name] = None
            continue
        out[s.name] = float(np.median(per[s.name]) * s.sigma * np.sqrt(count[s.name] / r))
    return out
