"""The verdict on a calibration: which collection x sensor detections are gross, which of them
a rejection round drops, and the status text.

The rule: a detection is *gross* when its normalised RMS, ``sqrt(mean(residual^2))`` divided by
its sensor's robust noise estimate (:func:`.noise.robust_sigmas`), exceeds the threshold
(``Options.outlier_threshold``, 5 by default). Pure numpy.
"""
import numpy as np

from .residuals import units

SUSPECT = 3.0         # detections above this many sigmas are listed in the results' ``outliers``
HALF = 0.5            # a round drops only detections at least this fraction as bad as its worst
MAX_FRACTION = 0.25   # rejection never drops more than this share of a sensor's detections
SHOWN = 5             # collections named in a status line

VERDICTS = ("converged", "converged_with_outliers", "failed", "stopped")


def detections(problem, point_blocks, robust=None):
    """Every detection's figures, worst first.

    Parameters
    ----------
    point_blocks : list
        Per-residual blocks (``evaluate(..., moments=False)``) at the estimate.
    robust : dict or None
        {sensor: robust noise sigma (sensor units) or None}; None (or a missing value) uses the
        sigma the residuals were divided by.

    Returns
    -------
    list of dict
        ``collection`` (and ``pattern`` when several patterns are used), ``sensor, rms`` (sensor
        units), ``units, normalised_rms, n_residuals, n_above_3sigma``, sorted by
        ``normalised_rms``, largest first.
    """
    out = []
    for b in point_blocks:
        s = b.sensor
        if not len(b.ci):
            continue
        ref = (robust or {}).get(s.name) or s.sigma
        r = b.r * (s.sigma / ref)            # normalised by the reference sigma
        u = units(b)
        starts = np.r_[0, np.flatnonzero(np.diff(b.ci)) + 1]
        n = np.diff(np.r_[starts, len(b.ci)])
        nrms = np.sqrt(np.add.reduceat(r * r, starts) / n)
        rms = np.sqrt(np.add.reduceat(u * u, starts) / n)
        big = np.add.reduceat((np.abs(r) > SUSPECT).astype(int), starts)
        for i, c in enumerate(b.ci[starts]):
            out.append(dict(problem.view_label(int(c)), sensor=s.name, rms=float(rms[i]), units=s.units,
                            normalised_rms=float(nrms[i]), n_residuals=int(n[i]), n_above_3sigma=int(big[i])))
    out.sort(key=lambda d: -d["normalised_rms"])
    return out


def view_of(d):
    """A detection's view: ``(collection, pattern or None)``."""
    return d["collection"], d.get("pattern")


def gross(dets, threshold):
    """The detections whose normalised RMS exceeds ``threshold``."""
    return [d for d in dets if d["normalised_rms"] > threshold]


def pick(bad, counts, rejected):
    """What a rejection round drops: ``(sure, candidates)``.

    Only collections whose worst gross detection is at least :data:`HALF` as bad as the worst of
    all take part (a detection that only looks bad because a worse one pulls the solution gets a
    second look after the re-solve). A collection with one gross detection gives it to ``sure``.
    Several gross detections in one view (they share its pattern pose, so one bad detection
    drags the others along) are ambiguous: the worst such view's (at most three) become the
    ``candidates``, of which the caller drops the one whose removal explains the data best. No sensor
    loses more than :data:`MAX_FRACTION` of its ``counts`` detections, nor its last one, counting the
    ``rejected`` ones so far.
    """
    if not bad:
        return [], []
    lost = {}
    for d in rejected:
        lost[d["sensor"]] = lost.get(d["sensor"], 0) + 1

    def allowed(d, extra=0):
        n, k = counts.get(d["sensor"], 0), lost.get(d["sensor"], 0) + extra + 1
        return k <= max(MAX_FRACTION * n, 1) and k < n
    by = {}
    for d in bad:  # worst first, so is every view's list
        if d["normalised_rms"] >= HALF * bad[0]["normalised_rms"] and allowed(d):
            by.setdefault(view_of(d), []).append(d)
    sure, candidates = [], []
    for ds in by.values():
        if len(ds) > 1:
            if not candidates:
                candidates = ds[:3]
            continue
        if allowed(ds[0]):
            lost[ds[0]["sensor"]] = lost.get(ds[0]["sensor"], 0) + 1
            sure.append(ds[0])
    candidates = [d for d in candidates if allowed(d)]
    return sure, candidates


def sigmas_text(x):
    """``155σ`` / ``7.2σ``."""
    return f"{x:.0f}σ" if x >= 10 else f"{x:.1f}σ"


def outliers_text(bad):
    """``007 (world_camera 155σ), 012 (lidar3d 7.2σ, lidar2d 6.1σ)``: worst collections first."""
    by = {}
    for d in bad:
        by.setdefault(d["collection"], []).append(d)
    parts = [f"{c} ({', '.join(d['sensor'] + ' ' + sigmas_text(d['normalised_rms']) for d in ds)})"
             for c, ds in by.items()]
    more = f", … ({len(parts) - SHOWN} more)" if len(parts) > SHOWN else ""
    return ", ".join(parts[:SHOWN]) + more


def rejected_text(rejected):
    """``007 world_camera (155σ), 012 lidar2d (6.1σ)`` (``007 board_2 world_camera`` with several patterns)."""
    return ", ".join(f"{d['collection']} {d['pattern'] + ' ' if d.get('pattern') else ''}{d['sensor']} "
                     f"({sigmas_text(d['normalised_rms'])})" for d in rejected)


def status_of(verdict, bad):
    """The status text of a verdict (one of :data:`VERDICTS`)."""
    if verdict == "converged_with_outliers":
        return "converged with outliers: " + outliers_text(bad)
    return verdict
