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


def components(blocks):
    """{(sensor, kind): [blocks]}: every sensor's residuals split into its noise components, ``kind``
    "main" (corners; LiDAR / depth board points) and "limit" (LiDAR / depth limit points)."""
    out = {}
    for b in blocks:
        name = b.sensor.name
        if isinstance(b, MomentBlock) or getattr(b, "limit", None) is None:
            out.setdefault((name, "main"), []).append(b)
            continue
        if b.limit.all():
            out.setdefault((name, "limit"), []).append(b)
        elif not b.limit.any():
            out.setdefault((name, "main"), []).append(b)
        else:
            out.setdefault((name, "main"), []).append(_split(b, ~b.limit))
            out.setdefault((name, "limit"), []).append(_split(b, b.limit))
    return out


def _count(bl):
    return sum(float(np.sum(b.n)) if isinstance(b, MomentBlock) else float(len(b.r)) for b in bl)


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
    comp = components(blocks)
    parts = {key: normal.build(bl, G, C, loss, k) for key, bl in comp.items()}
    tot = normal.Normal(*(sum(getattr(ne, f) for ne in parts.values()) for f in ("Hgg", "gg", "Hgl", "Hll", "gl")))
    S, _, Hinv, _ = normal.reduced(tot, 0.0)
    if G:
        Sn, d = _scaled(S)
        safe = np.where(d > 0, d, 1.0)
        Sinv = np.linalg.pinv(Sn, rcond=RCOND, hermitian=True) / np.outer(safe, safe)
    else:
        Sinv = np.zeros((0, 0))
    E = tot.Hgl @ Hinv if C else np.zeros((0, G, 6))                    # (C, G, 6)
    D = Hinv + np.einsum("cgi,gh,chj->cij", E, Sinv, E) if C else np.zeros((0, 6, 6))
    out = {}
    for key, ne in parts.items():
        share = float(np.sum(Sinv * ne.Hgg))
        if C:
            share += -2.0 * float(np.einsum("gh,chi,cgi->", Sinv, E, ne.Hgl)) + float(np.einsum("cij,cji->", D, ne.Hll))
        out[key] = _count(comp[key]) - share
    return out


def weighted_sum_sq(blocks, loss="linear", k=1.0):
    """{(sensor, kind): sum of rho'(r^2) r^2} of the residuals divided by the component's sigma
    (``sum r^2`` for the linear loss). The limit points' ``limit_factor`` (which only says how many
    of them count as independent) is taken out again."""
    out = {}
    for key, bl in components(blocks).items():
        v = 0.0
        for b in bl:
            if isinstance(b, MomentBlock):
                v += float(np.sum(b.sum_sq()))
                continue
            s = b.r * b.r
            w = s if loss == "linear" else normal.rho(s, loss, k)[1] * s
            if key[1] == "limit":
                w = w * (b.scale * b.sensor.sigma / b.sensor.sigma_limit) ** 2
            v += float(np.sum(w))
        out[key] = v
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
    for (name, kind), bl in components(point_blocks).items():
        if kind != "main":
            continue
        for b in bl:
            cuts = np.flatnonzero(np.diff(b.ci)) + 1
            per.setdefault(name, []).extend(float(np.sqrt(np.mean(seg ** 2))) for seg in np.split(b.r, cuts) if len(seg))
            count[name] = count.get(name, 0) + len(b.r)
    out = {}
    for s in problem.sensors:
        r = red.get((s.name, "main"), 0.0)
        if not per.get(s.name) or r < MIN_REDUNDANCY:
            out[s.name] = None
            continue
        out[s.name] = float(np.median(per[s.name]) * s.sigma * np.sqrt(count[s.name] / r))
    return out
