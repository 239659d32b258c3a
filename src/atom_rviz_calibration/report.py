"""The calibration report: a results table per sensor (against ground truth when known).

Pure Python; reads the calibrate command's results JSON (see calibrate_cli).
"""
import os

from .urdf import write_text_atomic

BARS = {"rgb": (2.0, 0.1), "depth": (5.0, 0.2), "lidar3d": (5.0, 0.2), "lidar2d": (5.0, 0.2)}  # mm, deg (SPEC §9)


def _f(v, fmt):
    return "-" if v is None else format(v, fmt)


def results_table(results):
    """Rows of text: one line per sensor with RMS, sigma and (if known) error vs ground truth."""
    head = (f"{'sensor':14s} {'modality':8s} {'RMS':>10s} {'n':>6s} {'σ t [mm]':>9s} {'σ r [deg]':>9s}"
            f" {'err t [mm]':>10s} {'err r [deg]':>11s} {'bar':>5s}")
    rows = [head, "-" * len(head)]
    for name, s in sorted(results.get("sensors", {}).items()):
        bar = BARS.get(s.get("modality"), (5.0, 0.2))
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
        "Accuracy bars (SPEC §9): cameras 2 mm / 0.1°, LiDARs 5 mm / 0.2°.", "",
        "```", *rows, "```", ""])
    write_text_atomic(os.path.abspath(path), text)
    return os.path.abspath(path)
