"""Results of a calibration: the machine-readable results dict (the panel reads it), the text
tables calibrate and evaluate print, and the Markdown report of a demo run.

Schema (keys the panel relies on)::

    {"status", "verdict", "exit_code", "message", "iterations", "elapsed",
     "sensors": {name: {"modality", "units", "rms" (= "rms_per_coordinate"), "rms_per_point",
                        "n_residuals", "noise_sigma", "noise_sigma_configured", "noise_sigma_estimated",
                        "noise_sigma_robust", "redundancy", "n_detections", "n_rejected",
                        "sigma_translation_mm", "sigma_rotation_deg", "error_translation_mm",
                        "error_rotation_deg", "transform": {"parent", "child", "trans", "quat"}}},
     "collections": {"000": {sensor: rms}}, "outliers": [...], "rejected": [...],
     "rejection": {"enabled", "threshold_sigma", "rounds"}, "noise_estimation",
     "outputs": {"urdf", "json", "errors"}, "anchored_sensors": [...],
     "joints": {...}, "additional_tfs": {...}, "patterns": {...}}   (see report_params)
"""
import os

import numpy as np

from ..fileio import atomic_write_text
from ..geometry import trans_quat_from_matrix, transform_error
from . import verdict as vd
from .report_params import joint_results, params_table, pattern_results, table, tf_results  # noqa: F401
from .residuals import units

__all__ = ["per_collection", "results_dict", "failure_dict", "sensor_table", "collection_table", "table",
           "results_table", "verdict_lines", "write_report", "ACCURACY_BARS", "EXIT_CODES", "RMS_NOTE", "params_table"]

#: Accuracy bars (translation mm, rotation deg) a calibrated sensor is checked against.
ACCURACY_BARS = {"rgb": (2.0, 0.1), "depth": (5.0, 0.2), "lidar3d": (5.0, 0.2), "lidar2d": (5.0, 0.2)}
EXIT_CODES = {"converged": 0, "failed": 1, "converged_with_outliers": 3, "stopped": 130}
RMS_NOTE = ("RMS coord: per coordinate, sqrt(mean(dx^2, dy^2)); RMS point: per corner, sqrt(mean(dx^2 + dy^2)) "
            "(OpenCV's reprojection error); LiDAR: both per point, along the beam. noise: each sensor's sigma "
            "estimated from its residuals (configured in brackets)")


def _rms(x):
    return float(np.sqrt(np.mean(x * x))) if len(x) else None


def _rms_point(b):
    """Per-point RMS of a block's residuals in its units (cameras: u, v rows interleaved)."""
    if not len(b.r):
        return None
    u = units(b)
    r = u.reshape(-1, 2) if b.sensor.is_camera else u[:, None]
    return float(np.sqrt(np.mean(np.sum(r * r, axis=1))))


def per_collection(problem, blocks, robust=None):
    """{collection: {sensor: RMS in the sensor's units}} and the outlier list: detections whose
    normalised RMS exceeds 3 (against ``robust`` {sensor: sigma} when given, else the sigma the
    residuals were divided by), worst first."""
    acc = {}
    for b in blocks:  # over every pattern the sensor saw in the collection
        if not len(b.r):
            continue
        u = units(b)
        cols = problem.view_collection[b.ci]
        ss = np.bincount(cols, weights=u * u, minlength=len(problem.collections))
        nn = np.bincount(cols, minlength=len(problem.collections))
        for c in np.flatnonzero(nn):
            acc[(int(c), b.sensor.name)] = float(np.sqrt(ss[c] / nn[c]))
    table = {c: {s.name: acc[(i, s.name)] for s in problem.sensors if (i, s.name) in acc}
             for i, c in enumerate(problem.collections)}
    judged = vd.detections(problem, blocks, robust)
    return table, [d for d in judged if d["normalised_rms"] > vd.SUSPECT]


def results_dict(problem, result, blocks, sigmas, truth=None, outputs=None, extra=None, outcome=None, cov=None,
                 truth_params=None):
    """The results JSON as a dict.

    Parameters
    ----------
    result : SolveResult or None (None when the solve never started)
    blocks : residual blocks at the final state (every residual: ``evaluate(..., moments=False)``)
    sigmas : {sensor: (sigma_t m, sigma_r rad, per-axis)} from covariance.transform_sigmas
    truth : {sensor: T_true (4, 4)} or None
    outcome : rounds.Outcome or None
        The verdict, rejections and noise estimates (None: the plain solver's status).
    cov : ndarray (G, G) or None
        The covariance of the global parameters (the joints', additional transforms' and fixed
        patterns' sigmas come from it).
    truth_params : {"joints": {joint: {param: value}}, "additional_tfs": {name: (4, 4)}} or None
    """
    noise = outcome.noise if outcome else {}
    counts = outcome.counts if outcome else {}
    n_rej = {}
    for d in (outcome.rejected if outcome else []):
        n_rej[d["sensor"]] = n_rej.get(d["sensor"], 0) + 1
    sensors = {}
    for b in blocks:
        s = b.sensor
        A = result.state.A[s.name]
        t, q = trans_quat_from_matrix(A)
        sig = sigmas.get(s.name)
        err = transform_error(A, truth[s.name]) if truth and s.name in truth else None
        nz = noise.get(s.name, {})
        rms = _rms(units(b)) if len(b.r) else None
        sensors[s.name] = {
            "modality": s.modality, "units": s.units, "rms": rms, "rms_per_coordinate": rms,
            "rms_per_point": _rms_point(b),
            "n_residuals": int(len(b.r)), "anchored": bool(s.anchored), "noise_sigma": s.sigma,
            "noise_sigma_configured": s.sigma_configured if s.sigma_configured is not None else s.sigma,
            "noise_sigma_estimated": nz.get("estimated"), "noise_sigma_robust": nz.get("robust"),
            "redundancy": nz.get("redundancy"), "n_detections": int(len(np.unique(b.ci))),
            "noise_sigma_limit": None if s.is_camera else s.sigma_limit,
            "noise_sigma_limit_estimated": nz.get("limit_estimated"),
            "n_rejected": n_rej.get(s.name, 0),
            "sigma_translation_mm": (0.0 if s.anchored else None) if sig is None else sig[0] * 1e3,
            "sigma_rotation_deg": (0.0 if s.anchored else None) if sig is None else float(np.rad2deg(sig[1])),
            "sigma_axes": None if sig is None else {"rotation_deg": np.rad2deg(sig[2][:3]).tolist(),
                                                     "translation_mm": (sig[2][3:] * 1e3).tolist()},
            "error_translation_mm": None if err is None else err[0] * 1e3,
            "error_rotation_deg": None if err is None else float(np.rad2deg(err[1])),
            "transform": {"parent": s.cal_parent, "child": s.cal_child, "trans": t.tolist(), "quat": q.tolist()},
        }
        if s.is_camera:
            sensors[s.name]["intrinsics"] = np.asarray(result.state.K.get(s.name, s.intrinsics)).tolist()
    robust = {n: v.get("robust") for n, v in noise.items()}
    table, outliers = per_collection(problem, blocks, robust if outcome else None)
    threshold = problem.options.outlier_threshold
    if outcome is None:
        for o in outliers:
            o["gross"] = bool(o["normalised_rms"] > threshold)
    else:  # the verdict's gross detections (the robust check may have found them)
        gross = {(vd.view_of(d), d["sensor"]): d for d in outcome.gross}
        for o in outliers:
            o["gross"] = (vd.view_of(o), o["sensor"]) in gross
        seen = {(vd.view_of(o), o["sensor"]) for o in outliers}
        outliers += [dict(d, gross=True) for k, d in gross.items() if k not in seen]
        outliers.sort(key=lambda o: (not o["gross"], -o["normalised_rms"]))
    verdict = outcome.verdict if outcome else result.status
    out = {"status": outcome.status if outcome else result.status, "verdict": verdict,
           "exit_code": EXIT_CODES.get(verdict, 1), "message": outcome.message if outcome else result.message,
           "iterations": result.iterations, "elapsed": result.elapsed, "sensors": sensors, "collections": table,
           "outliers": outliers, "outputs": {"urdf": None, "json": None, "errors": {}},
           "dropped_collections": dict(problem.dropped), "anchored_sensor": problem.anchored_sensor,
           "loss": problem.options.loss, "warnings": list(getattr(result, "warnings", [])),
           "rejection": {"enabled": bool(problem.options.reject_outliers), "threshold_sigma": threshold,
                         "rounds": outcome.rounds if outcome else 0},
           "rejected": [dict(d) for d in (outcome.rejected if outcome else [])],
           "noise_estimation": "estimated" if problem.options.estimate_noise else "configured"}
    tp = truth_params or {}
    out.update(anchored_sensors=list(problem.anchored),
               joints=joint_results(problem, result.state, cov, tp.get("joints")),
               additional_tfs=tf_results(problem, result.state, cov, tp.get("additional_tfs")),
               patterns=pattern_results(problem, result.state, cov))
    if counts:
        out["detections_at_start"] = dict(counts)
    out["outputs"].update(outputs or {})
    out.update(extra or {})
    return out


def failure_dict(message, status="failed", code=1):
    """A results dict for a run that failed before producing an estimate (``code``: its exit code)."""
    return {"status": status, "verdict": status, "exit_code": code, "message": message, "iterations": 0,
            "elapsed": 0.0, "sensors": {}, "collections": {}, "outliers": [], "rejected": [],
            "outputs": {"urdf": None, "json": None, "errors": {}}}


def _fmt(v, scale=1.0, nd=3):
    return "-" if v is None else f"{v * scale:.{nd}f}"


def sensor_table(res):
    """Per-sensor table: RMS per coordinate and per point (px or mm), residual count, noise sigma
    (estimated, configured), sigma of the transform and error vs ground truth. See :data:`RMS_NOTE`."""
    rows = [("sensor", "modality", "RMS coord", "RMS point", "unit", "n", "noise (configured)", "sigma_t mm",
             "sigma_r deg", "err_t mm", "err_r deg")]
    for name, s in res["sensors"].items():
        mm = s["units"] == "m"
        f = 1e3 if mm else 1.0
        cfg = s.get("noise_sigma_configured")
        noise = _fmt(s.get("noise_sigma"), f, 3 if mm else 4) + (f" ({_fmt(cfg, f, 3)})" if cfg is not None else "")
        rows.append((name + (" (anchored)" if s.get("anchored") else ""), s["modality"],
                     _fmt(s["rms"], f), _fmt(s.get("rms_per_point"), f), "mm" if mm else "px", str(s["n_residuals"]),
                     noise, _fmt(s["sigma_translation_mm"]), _fmt(s["sigma_rotation_deg"], nd=4),
                     _fmt(s["error_translation_mm"]), _fmt(s["error_rotation_deg"], nd=4)))
    return table(rows)


def collection_table(res):
    """Per-collection RMS per sensor (px / mm)."""
    names = list(res["sensors"])
    rows = [("collection",) + tuple(f"{n} [{'mm' if res['sensors'][n]['units'] == 'm' else 'px'}]" for n in names)]
    for c, d in res["collections"].items():
        rows.append((c,) + tuple(_fmt(d.get(n), 1e3 if res["sensors"][n]["units"] == "m" else 1.0) for n in names))
    return table(rows)


def _f(v, fmt):
    return "-" if v is None else format(v, fmt)


def results_table(results):
    """Rows of text: one line per sensor with RMS (per coordinate and per point), noise, sigma and
    (if known) error vs ground truth and whether it is within its :data:`ACCURACY_BARS`."""
    head = (f"{'sensor':14s} {'modality':8s} {'RMS coord':>12s} {'RMS point':>10s} {'noise':>10s} {'n':>6s}"
            f" {'σ t [mm]':>9s} {'σ r [deg]':>9s} {'err t [mm]':>10s} {'err r [deg]':>11s} {'bar':>5s}")
    rows = [head, "-" * len(head)]
    for name, s in sorted(results.get("sensors", {}).items()):
        bar = ACCURACY_BARS.get(s.get("modality"), (5.0, 0.2))
        et, er = s.get("error_translation_mm"), s.get("error_rotation_deg")
        verdict = "-" if et is None or er is None else ("ok" if et <= bar[0] and er <= bar[1] else "MISS")
        rms = f"{_f(s.get('rms'), '.4g')} {s.get('units', '')}"
        rows.append(f"{name:14s} {s.get('modality', ''):8s} {rms:>12s} {_f(s.get('rms_per_point'), '10.4g')}"
                    f" {_f(s.get('noise_sigma'), '10.4g')} {s.get('n_residuals', 0):6d}"
                    f" {_f(s.get('sigma_translation_mm'), '9.3f')} {_f(s.get('sigma_rotation_deg'), '9.4f')}"
                    f" {_f(et, '10.3f')} {_f(er, '11.4f')} {verdict:>5s}")
    return rows


def verdict_lines(results):
    """Lines on what was rejected and which gross detections are left (empty when neither)."""
    lines = [f"rejected: collection {d['collection']} sensor {d['sensor']}: {d.get('reason', '')}"
             for d in results.get("rejected", [])]
    lines += [f"gross: collection {o['collection']} sensor {o['sensor']}: normalised RMS {o['normalised_rms']:.1f}"
              for o in results.get("outliers", []) if o.get("gross")]
    return lines


def write_report(path, results, dataset, wall_time):
    """Write a Markdown report of one calibration run atomically; print its tables; return ``path``."""
    rows = results_table(results)
    for r in rows:
        print(r, flush=True)
    params = params_table(results)
    if params:
        print(params, flush=True)
    n_coll = len(dataset.get("collections", {}))
    extra = verdict_lines(results)
    text = "\n".join([
        "# Calibration report", "",
        f"- status: {results.get('status')} ({results.get('message', '')})",
        f"- collections: {n_coll}; solver iterations: {results.get('iterations')}; "
        f"solve time: {results.get('elapsed', 0):.2f} s; whole run: {wall_time:.1f} s",
        f"- calibrated URDF: {results.get('outputs', {}).get('urdf')}",
        *[f"- {x}" for x in extra], "",
        "Accuracy bars: cameras 2 mm / 0.1°, LiDARs 5 mm / 0.2°. " + RMS_NOTE + ".", "",
        "```", *rows, "```", ""]
        + (["Joints and additional transforms (value, sigma and error in mm / deg):", "", "```", params, "```", ""]
           if params else []))
    return atomic_write_text(os.path.abspath(path), text)
