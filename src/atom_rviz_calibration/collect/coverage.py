"""Coverage: how well the collections saved so far determine every sensor's atomic transform.

From the information matrix of the calibration problem the saved collections make (built as
``calibrate`` builds it with its default flags, linearised at the current estimate, with the
configured noise sigmas), the standard deviation of every sensor's six degrees of freedom, each
compared with a target. Pure Python (numpy + the optimiser); never imports rospy.

Degrees of freedom are those of the optimiser's increment of the atomic transform ``parent_link ->
child_link``: x y z (m) along the child link's axes and roll pitch yaw (rad) about them.
"""
import math

import cv2
import numpy as np

from ..errors import AtomError
from ..optim import Options, build_problem, evaluate, initial_state
from ..optim import normal
from ..optim.camera import CameraModelError
from ..optim.uncertainty import RCOND, null_directions

#: The degrees of freedom, in message order; and their names in the optimiser's layout.
DOFS = ("x", "y", "z", "roll", "pitch", "yaw")
LAYOUT_AXES = ("tx", "ty", "tz", "rx", "ry", "rz")
#: Default targets: 5 mm and 0.1 degree.
TARGET_M = 0.005
TARGET_RAD = math.radians(0.1)

HINTS = {
    "x": "move the board across the view and to other distances",
    "y": "move the board across the view and to other distances",
    "z": "raise and lower the board, and bring it nearer and further",
    "roll": "tilt the board (lean it left/right)",
    "pitch": "tilt the board (lean it forwards/backwards)",
    "yaw": "turn the board about its vertical axis, and show it at the sides of the view",
}


def target_sigmas(target_m=TARGET_M, target_rad=TARGET_RAD):
    """The target (6,): x y z in m, roll pitch yaw in rad."""
    return np.array([target_m] * 3 + [target_rad] * 3, dtype=float)


def percent(sigma, target):
    """``100 * min(1, target / sigma)`` per DOF; 0 where sigma is NaN (unobservable). Shapes (..., 6)."""
    sigma = np.asarray(sigma, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        p = 100.0 * np.minimum(1.0, np.asarray(target, dtype=float) / sigma)
    return np.where(np.isfinite(sigma) & (sigma >= 0), np.nan_to_num(p, nan=100.0, posinf=100.0), 0.0)


def sigmas_from_problem(problem, state):
    """``{sensor: sigma (6,)}`` (x y z m, roll pitch yaw rad; NaN where unobservable) at ``state``.

    The covariance is the inverse of the Schur complement of the normal equations (pattern poses
    marginalised), with the residuals weighted by the sensors' configured sigmas and not rescaled by
    the residual variance (at an initial estimate the residuals are not noise).
    """
    lay = problem.layout
    blocks = evaluate(problem, state, jac=True)
    ne = normal.build(blocks, lay.n_global, lay.n_local, "linear", 1.0)
    S = normal.reduced(ne, 0.0)[0]
    if not len(S):
        return {}
    d = np.sqrt(np.maximum(np.diag(S), 0.0))
    safe = np.where(d > 0, d, 1.0)
    cov = np.linalg.pinv(S / np.outer(safe, safe), rcond=RCOND, hermitian=True) / np.outer(safe, safe)
    null = set()
    for block, axes in null_directions(problem, S):
        null.update((block, a) for a in axes)
    out = {}
    for name, idx in lay.atomic.items():
        axes = [lay.names[i][1] for i in idx]
        sd = np.sqrt(np.maximum(np.diag(cov)[idx], 0.0))
        row = []
        for a in LAYOUT_AXES:
            k = axes.index(a)
            row.append(math.nan if (name, a) in null or d[idx[k]] == 0 else float(sd[k]))
        out[name] = np.array(row)
    return out


def hint_for(sensor, dof, modality=None):
    """A plain sentence for the weakest DOF, e.g. ``lidar2d roll: tilt the board (lean it left/right)``."""
    text = HINTS[dof]
    if modality == "lidar2d" and dof in ("z", "roll", "pitch"):
        text += "; the scan line must cross it at other heights"
    return f"{sensor}: {text} in the next collections"


def _fmt(dof, value):
    if not math.isfinite(value):
        return "unobservable"
    return f"{math.degrees(value):.2f}°" if dof in DOFS[3:] else f"{value * 1000:.1f} mm"


def summarise(sigmas, target, sensors=None, modalities=None, n_collections=0):
    """The Coverage message's fields from ``{sensor: sigma (6,)}``.

    Returns
    -------
    dict
        ``sensors``, ``sigma`` (6 per sensor, flat), ``target_sigma`` (6,), ``percent`` (flat),
        ``weakest``, ``hint``, ``sufficient``, ``overall_percent``, ``message``, ``status`` "ok".
    """
    names = [s for s in (sensors or list(sigmas)) if s in sigmas]
    sig = np.array([sigmas[s] for s in names], dtype=float).reshape(-1, 6)
    pct = percent(sig, target)
    out = {"n_collections": int(n_collections), "sensors": names, "sigma": sig.reshape(-1).tolist(),
           "target_sigma": list(map(float, target)), "percent": pct.reshape(-1).tolist(), "status": "ok"}
    if not names:
        out.update(weakest="", hint="", sufficient=False, overall_percent=0.0,
                   message="coverage: no sensor to calibrate")
        return out
    # weakest: the lowest percentage; among full ones (or ties) the largest sigma / target
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(np.isfinite(sig), sig / np.asarray(target), np.inf)
    i, j = min(np.ndindex(*pct.shape), key=lambda ij: (pct[ij], -ratio[ij]))
    s, dof = names[i], DOFS[j]
    overall = float(np.mean(pct))
    sufficient = bool(np.all(pct >= 100.0 - 1e-9))
    out.update(weakest=f"{s} {dof}", sufficient=sufficient, overall_percent=overall,
               hint="" if sufficient else hint_for(s, dof, (modalities or {}).get(s)))
    shown = 100 if sufficient else min(99, int(math.floor(overall)))
    out["message"] = (f"coverage {shown} % — " + ("every degree of freedom at its target; weakest: "
                                                        if sufficient else "weakest: ")
                      + f"{s} {dof} (σ {_fmt(dof, sig[i, j])}, target {_fmt(dof, target[j])})")
    return out


def not_enough(reason, n_collections, target):
    """The fields of a Coverage that could not be computed (``status`` ``not_enough_data``)."""
    return {"n_collections": int(n_collections), "sensors": [], "sigma": [], "target_sigma": list(map(float, target)),
            "percent": [], "weakest": "", "hint": "save collections in which the sensors see the pattern",
            "sufficient": False, "overall_percent": 0.0, "message": f"coverage: {reason}", "status": "not_enough_data"}


def coverage(dataset, load_data, target=None, collections=None, description=None):
    """Coverage of a dataset (see the module docstring).

    Parameters
    ----------
    dataset : dict
        An ATOM dataset (as collect_data keeps it).
    load_data : callable
        ``load_data(collection, sensor)``: one side file (as calibrate's loader).
    target : array (6,), optional
        x y z (m), roll pitch yaw (rad); default :func:`target_sigmas`.
    collections : list of str, optional
        Only these collections (default: all).
    description : callable, optional
        Returns the robot description (geometry Robot), for joints the dataset does not describe
        (default: the description the dataset names).

    Returns
    -------
    dict
        The fields of :func:`summarise` or :func:`not_enough`; never raises on bad data.
    """
    target = target_sigmas() if target is None else np.asarray(target, dtype=float)
    n = len(dataset.get("collections") or {}) if collections is None else len(collections)
    if n == 0:
        return not_enough("no collections yet", 0, target)
    try:
        problem = build_problem(dataset, load_data, Options(collections=collections, estimate_noise=False,
                                                         description=description))
        sig = sigmas_from_problem(problem, initial_state(problem))
    except (AtomError, CameraModelError, np.linalg.LinAlgError) as exc:
        return not_enough(str(exc).split("\n")[0], n, target)
    order = [s for s in (dataset.get("sensors") or {}) if s in sig]
    modalities = {s: (dataset["sensors"][s] or {}).get("modality") for s in order}
    out = summarise(sig, target, order, modalities, n)
    used = len(problem.collections)
    if used < n:
        out["message"] += f" ({used} of {n} collections usable)"
    return out


def corner_cells(corners_uv, width, height, grid=(8, 6)):
    """Cells (gy, gx) of a ``grid`` (columns, rows) over a width x height image that the corners touch."""
    uv = np.asarray(corners_uv, dtype=float).reshape(-1, 2)
    uv = uv[np.all(np.isfinite(uv), axis=1)]
    gx = np.clip((uv[:, 0] / max(width, 1) * grid[0]).astype(int), 0, grid[0] - 1)
    gy = np.clip((uv[:, 1] / max(height, 1) * grid[1]).astype(int), 0, grid[1] - 1)
    return set(zip(gy.tolist(), gx.tolist()))


def coverage_image(image, corner_sets, grid=(8, 6)):
    """Where in the image the saved corners have been: a heat map over the dimmed image.

    Parameters
    ----------
    image : ndarray, shape (h, w, 3) uint8 or None
        The last saved image (None: a black background; then ``grid`` cells of 80 px).
    corner_sets : list of ndarray, shape (n, 2)
        Detected corners (px) of every collection that detected the pattern.
    grid : (int, int)
        Columns, rows.

    Returns
    -------
    ndarray, shape (h, w, 3), uint8
        Each cell tinted from red (no collection) to green (3 or more), with its count, and a
        caption with the number of collections.
    """
    if image is None:
        image = np.zeros((grid[1] * 80, grid[0] * 80, 3), np.uint8)
    img = (np.asarray(image)[..., :3].astype(np.float32) * 0.4).astype(np.uint8)
    h, w = img.shape[:2]
    counts = np.zeros((grid[1], grid[0]), int)
    for uv in corner_sets:
        for gy, gx in corner_cells(uv, w, h, grid):
            counts[gy, gx] += 1
    overlay = img.copy()
    scale = max(0.35, w / 1600.0)
    for gy in range(grid[1]):
        for gx in range(grid[0]):
            x0, x1 = int(gx * w / grid[0]), int((gx + 1) * w / grid[0])
            y0, y1 = int(gy * h / grid[1]), int((gy + 1) * h / grid[1])
            f = min(counts[gy, gx], 3) / 3.0
            colour = (0, int(200 * f), int(200 * (1 - f)))
            cv2.rectangle(overlay, (x0, y0), (x1, y1), colour, -1)
            cv2.rectangle(img, (x0, y0), (x1, y1), (90, 90, 90), 1)
            cv2.putText(img, str(counts[gy, gx]), (x0 + 4, y0 + int(22 * scale / 0.35 * 0.5) + 6),
                        cv2.FONT_HERSHEY_SIMPLEX, scale, (255, 255, 255), 1, cv2.LINE_AA)
    img = cv2.addWeighted(overlay, 0.35, img, 0.65, 0)
    covered = int(np.count_nonzero(counts))
    cv2.putText(img, f"{len(corner_sets)} collections - {covered}/{counts.size} cells covered", (10, h - 12),
                cv2.FONT_HERSHEY_SIMPLEX, 1.4 * scale, (255, 255, 255), 1, cv2.LINE_AA)
    return img
