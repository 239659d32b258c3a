"""Results of a calibration: the machine-readable results dict (the panel reads it), the text
tables calibrate and evaluate print, and the Markdown report of a demo run.

Schema (keys the panel relies on)::

    {"status", "message", "iterations", "elapsed",
     "sensors": {name: {"modality", "units", "rms", "n_residuals", "sigma_translation_mm",
                        "sigma_rotation_deg", "error_translation_mm", "error_rotation_deg",
                        "transform": {"parent", "child", "trans", "quat"}}},
     "collections": {"000": {sensor: rms}}, "outliers": [...], "outputs": {"urdf", "json"}}
"""
import os

import numpy as np

from ..fileio import atomic_write_text
from ..geometry import trans_quat_from_matrix, transform_error

__all__ = ["per_collection", "results_dict", "failure_dict", "sensor_table", "collection_table", "table",
           "results_table", "write_report", "ACCURACY_BARS"]

OUTLIER_NRMS = 3.0
#: Accuracy bars (translation mm, rotation deg) a calibrated sensor is checked against.
ACCURACY_BARS = {"rgb": (2.0, 0.1), "depth": (5.0, 0.2), "lidar3d": (5.0, 0.2), "lidar2d": (5.0, 0.2)}


def _rms(x):
    return float(np.sqrt(np.mean(x * x))) if len(x) else None


def per_collection(problem, blocks):
    """{collection: {sensor: RMS in the sensor's units}} and the outlier list (normalised RMS > 3)."""
    table, outliers = {c: {} for c in problem.collections}, []
    for b in blocks:
        s = b.sensor
        if not len(b.ci):
            continue
        cuts = np.flatnonzero(np.diff(b.ci)) + 1
        for seg in np.split(np.arange(len(b.ci)), cuts):
            c = problem.collections[int(b.ci[seg[0]])]
            nrms = _rms(b.r[seg])
            table[c][s.name] = nrms * s.sigma
            n_big = int(np.sum(np.abs(b.r[seg]) > OUTLIER_NRMS))
            if nrms > OUTLIER_NRMS:
                outliers.append({"collection": c, "sensor": s.name, "rms": nrms * s.sigma, "units": s.units,
                                 "normalised_rms": nrms, "n_residuals": int(len(seg)), "n_above_3sigma": n_big})
    outliers.sort(key=lambda o: -o["normalised_rms"])
    return table, outliers


def results_dict(problem, result, blocks, sigmas, truth=None, outputs=None, extra=None):
    """The results JSON as a dict.

    Parameters
    ----------
    result : SolveResult or None (None when the solve never started)
    blocks : residual blocks at the final state
    sigmas : {sensor: (sigma_t m, sigma_r rad, per-axis)} from covariance.transform_sigmas
    truth : {sensor: T_true (4, 4)} or None
    """
    sensors = {}
    for b in blocks:
        s = b.sensor
        A = result.state.A[s.name]
        t, q = trans_quat_from_matrix(A)
        sig = sigmas.get(s.name)
        err = transform_error(A, truth[s.name]) if truth and s.name in truth else None
        sensors[s.name] = {
            "modality": s.modality, "units": s.units, "rms": _rms(b.r) * s.sigma if len(b.r) else None,
            "n_residuals": int(len(b.r)), "anchored": bool(s.anchored), "noise_sigma": s.sigma,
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
    table, outliers = per_collection(problem, blocks)
    out = {"status": result.status, "message": result.message, "iterations": result.iterations,
           "elapsed": result.elapsed, "sensors": sensors, "collections": table, "outliers": outliers,
           "outputs": {"urdf": None, "json": None}, "dropped_collections": dict(problem.dropped),
           "anchored_sensor": problem.anchored_sensor, "loss": problem.options.loss,
           "warnings": list(getattr(result, "warnings", []))}
    out["outputs"].update(outputs or {})
    out.update(extra or {})
    return out


def failure_dict(message, status="failed"):
    """A results dict for a run that failed before producing an estimate."""
    return {"status": status, "message": message, "iterations": 0, "elapsed": 0.0, "sensors": {},
            "collections": {}, "outliers": [], "outputs": {"urdf": None, "json": None}}


def _fmt(v, scale=1.0, nd=3):
    return "-" if v is None else f"{v * scale:.{nd}f}"


def sensor_table(res):
    """Per-sensor table: RMS (px or mm), residual count, sigma and error vs ground truth."""
    rows = [("sensor", "modality", "RMS", "unit", "n", "sigma_t mm", "sigma_r deg", "err_t mm", "err_r deg")]
    for name, s in res["sensors"].items():
        mm = s["units"] == "m"
        rows.append((name + (" (anchored)" if s.get("anchored") else ""), s["modality"],
                     _fmt(s["rms"], 1e3 if mm else 1.0), "mm" if mm else "px", str(s["n_residuals"]),
                     _fmt(s["sigma_translation_mm"]), _fmt(s["sigma_rotation_deg"], nd=4),
                     _fmt(s["error_translation_mm"]), _fmt(s["error_rotation_deg"], nd=4)))
    return table(rows)


def collection_table(res):
    """Per-collection RMS per sensor (px / mm)."""
    names = list(res["sensors"])
    rows = [("collection",) + tuple(f"{n} [{'mm' if res['sensors'][n]['units'] == 'm' else 'px'}]" for n in names)]
    for c, d in res["collections"].items():
        rows.append((c,) + tuple(_fmt(d.get(n), 1e3 if res["sensors"][n]["units"] == "m" else 1.0) for n in names))
    return table(rows)


def table(rows):
    w = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = ["  ".join(c.ljust(w[i]) for i, c in enumerate(r)) for r in rows]
    lines.insert(1, "  ".join("-" * x for x in w))
    return "\n".join(lines)


def _f(v, fmt):
    return "-" if v is None else format(v, fmt)


def results_table(results):
    """Rows of text: one line per sensor with RMS, sigma and (if known) error vs ground truth and
    whether it is within its :data:`ACCURACY_BARS`."""
    head = (f"{'sensor':14s} {'modality':8s} {'RMS':>10s} {'n':>6s} {'σ t [mm]':>9s} {'σ r [deg]':>9s}"
            f" {'err t [mm]':>10s} {'err r [deg]':>11s} {'bar':>5s}")
    rows = [head, "-" * len(head)]
    for name, s in sorted(results.get("sensors", {}).items()):
        bar = ACCURACY_BARS.get(s.get("modality"), (5.0, 0.2))
        et, er = s.get("error_translation_mm"), s.get("error_rotation_deg")
        verdict = "-" if et is None or er is None else ("ok" if et <= bar[0] and er <= bar[1] else "MISS")
        rms = f"{_f(s.get('rms'), '.4g')} {s.get('units', '')}"
        rows.append(f"{name:14s} {s.get('modality', ''):8s} {rms:>10s} {s.get('n_residuals', 0):6d}"
                    f" {_f(s.get('sigma_translation_mm'), '9.3f')} {_f(s.get('sigma_rotation_deg'), '9.4f')}"
                    f" {_f(et, '10.3f')} {_f(er, '11.4f')} {verdict:>5s}")
    return rows


def write_report(path, results, dataset, wall_time):
    """Write a Markdown report of one calibration run atomically; print its table; return ``path``."""
    rows = results_table(results)
    for r in rows:
        print(r, flush=True)
    n_coll = len(dataset.get("collections", {}))
    text = "\n".join([
        "# Calibration report", "",
        f"- status: {results.get('status')} ({results.get('message', '')})",
        f"- collections: {n_coll}; solver iterations: {results.get('iterations')}; "
        f"solve time: {results.get('elapsed', 0):.2f} s; whole run: {wall_time:.1f} s",
        f"- calibrated URDF: {results.get('outputs', {}).get('urdf')}", "",
        "Accuracy bars: cameras 2 mm / 0.1°, LiDARs 5 mm / 0.2°.", "",
        "```", *rows, "```", ""])
    return atomic_write_text(os.path.abspath(path), text)
