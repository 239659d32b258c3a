"""The results of the parameters besides the sensors: calibrated joints, additional transforms
and patterns (the ``joints``, ``additional_tfs`` and ``patterns`` keys of the results JSON), and
their text table.

``joints.<j>``::

    {"type", "parent", "child", "axis", "origin": {"xyz" [m], "rpy" [rad]}, "position_bias",
     "params": {param: {"value", "initial", "sigma", "units", "true", "error", "error_sigma",
                        "observable"}}}

``error`` is value minus truth (units of the parameter; null without a truth), ``error_sigma`` its
ratio to ``sigma``. ``additional_tfs.<name>`` has the sensor-like keys ``parent``, ``child``,
``transform``, ``sigma_translation_mm``, ``sigma_rotation_deg``, ``sigma_axes``,
``error_translation_mm``, ``error_rotation_deg``. Pure numpy.
"""
import numpy as np

from ..geometry import trans_quat_from_matrix, transform_error, xyz_rpy_from_matrix
from .joints import PARAMS
from .uncertainty import joint_sigmas, transform_sigmas

__all__ = ["joint_results", "tf_results", "pattern_results", "params_table", "table"]


def _ratio(err, sigma):
    return None if err is None or not sigma else abs(err) / sigma


def joint_results(problem, state, cov, truth=None):
    """``{joint: {...}}`` (see the module doc); ``truth`` {joint: {param: true value}} or None."""
    sig = joint_sigmas(problem, cov) if cov is not None else {}
    out = {}
    for name, jm in problem.joints.items():
        p = state.J[name]
        O = jm.origin(p)
        xyz, rpy = xyz_rpy_from_matrix(O)
        true = (truth or {}).get(name) or {}
        params = {}
        for param in jm.param_names:
            i = PARAMS.index(param)
            s = sig.get(name, {}).get(param)
            t = true.get(param)
            err = None if t is None else float(p[i] - t)
            params[param] = {"value": float(p[i]), "initial": float(jm.initial[i]), "sigma": s,
                             "units": jm.unit(param), "true": None if t is None else float(t), "error": err,
                             "error_sigma": _ratio(err, s)}
        out[name] = {"type": jm.type, "parent": jm.parent, "child": jm.child, "axis": jm.axis.tolist(),
                     "origin": {"xyz": xyz.tolist(), "rpy": rpy.tolist()}, "position_bias": float(p[6]),
                     "params": params}
    return out


def tf_results(problem, state, cov, truth=None):
    """``{additional transform: {...}}``; ``truth`` {name: T_true (4, 4)} or None."""
    sig = transform_sigmas(problem, cov, problem.layout.tfs) if cov is not None else {}
    out = {}
    for name, tf in problem.tfs.items():
        T = state.T[name]
        t, q = trans_quat_from_matrix(T)
        s = sig.get(name)
        err = transform_error(T, truth[name]) if truth and name in truth else None
        out[name] = {"parent": tf.parent, "child": tf.child, "transform": {"parent": tf.parent, "child": tf.child,
                                                                           "trans": t.tolist(), "quat": q.tolist()},
                     "sigma_translation_mm": None if s is None else s[0] * 1e3,
                     "sigma_rotation_deg": None if s is None else float(np.rad2deg(s[1])),
                     "sigma_axes": None if s is None else {"rotation_deg": np.rad2deg(s[2][:3]).tolist(),
                                                           "translation_mm": (s[2][3:] * 1e3).tolist()},
                     "error_translation_mm": None if err is None else err[0] * 1e3,
                     "error_rotation_deg": None if err is None else float(np.rad2deg(err[1]))}
    return out


def pattern_results(problem, state, cov):
    """``{pattern: {"parent", "link", "fixed", "anchored", "n_views", "transform" (fixed or
    anchored: its pose, else null), "sigma_translation_mm", "sigma_rotation_deg"}}``."""
    sig = transform_sigmas(problem, cov, problem.layout.patterns) if cov is not None else {}
    out = {}
    for k, p in enumerate(problem.patterns):
        views = np.flatnonzero(problem.view_pattern == k)
        one = p.fixed or p.anchored
        tq = trans_quat_from_matrix(state.B[views[0]]) if one and len(views) else None
        s = sig.get(p.name)
        out[p.name] = {"parent": p.parent, "link": p.link, "fixed": p.fixed, "anchored": p.anchored,
                       "n_views": int(len(views)),
                       "transform": None if tq is None else {"trans": tq[0].tolist(), "quat": tq[1].tolist()},
                       "sigma_translation_mm": None if s is None else s[0] * 1e3,
                       "sigma_rotation_deg": None if s is None else float(np.rad2deg(s[1]))}
    return out


def _fmt(v, nd):
    return "-" if v is None else f"{v:.{nd}f}"


def table(rows):
    """Rows of text cells (the first is the header) as an aligned text table."""
    w = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = ["  ".join(c.ljust(w[i]) for i, c in enumerate(r)) for r in rows]
    lines.insert(1, "  ".join("-" * x for x in w))
    return "\n".join(lines)


def params_table(res):
    """Text table of the calibrated joint parameters and additional transforms (mm / deg), or ""."""
    rows = [("joint / transform", "parameter", "value", "sigma", "unit", "error", "error/sigma")]
    for name, j in (res.get("joints") or {}).items():
        for param, p in j["params"].items():
            f, unit = (1e3, "mm") if p["units"] == "m" else (float(np.rad2deg(1.0)), "deg")
            rows.append((name, param, _fmt(p["value"] * f, 4), _fmt(None if p["sigma"] is None else p["sigma"] * f, 4),
                         unit, _fmt(None if p["error"] is None else p["error"] * f, 4), _fmt(p["error_sigma"], 2)))
    for name, t in (res.get("additional_tfs") or {}).items():
        rows.append((name, "translation", "-", _fmt(t["sigma_translation_mm"], 3), "mm",
                     _fmt(t["error_translation_mm"], 3), _fmt(_ratio(t["error_translation_mm"], t["sigma_translation_mm"]), 2)))
        rows.append((name, "rotation", "-", _fmt(t["sigma_rotation_deg"], 4), "deg", _fmt(t["error_rotation_deg"], 4),
                     _fmt(_ratio(t["error_rotation_deg"], t["sigma_rotation_deg"]), 2)))
    return table(rows) if len(rows) > 1 else ""
