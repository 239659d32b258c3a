"""A problem without some collection x sensor detections (what outlier rejection drops).

The measurements are sliced out of the already built problem (nothing is read again); a
collection left with no detection at all is removed, with its pattern pose. Pure numpy.
"""
import copy

import numpy as np

from .problem import Problem, finish_lidar

_ROWS_CAMERA = ("X", "uv")
_ROWS_LIDAR = ("points", "is_limit", "limit_offset")


def without(problem, pairs, reason="rejected as an outlier"):
    """``(new problem, kept)``: ``problem`` without the detections ``pairs``.

    Parameters
    ----------
    problem : Problem
    pairs : iterable of (collection key, sensor name)
    reason : str
        Recorded in ``dropped`` for a collection that loses every detection.

    Returns
    -------
    Problem
        Sharing nothing mutable with ``problem`` (its sensors are copies).
    kept : ndarray of int
        Indices (into ``problem.collections``) of the collections kept, to slice a state's
        per-collection pattern poses with.
    """
    from .residuals import Layout  # noqa: PLC0415 (residuals imports problem)
    drop = {}
    for c, name in pairs:
        drop.setdefault(name, set()).add(problem.collections.index(c))
    masks, used = {}, np.zeros(len(problem.collections), bool)
    for s in problem.sensors:
        masks[s.name] = ~np.isin(s.ci, sorted(drop.get(s.name, ())))
        used[np.unique(s.ci[masks[s.name]])] = True
    kept = np.flatnonzero(used)
    remap = np.full(len(problem.collections), -1)
    remap[kept] = np.arange(len(kept))
    sensors = []
    for s in problem.sensors:
        n = copy.copy(s)
        rows = masks[s.name]
        n.P, n.Q, n.ci = s.P[kept], s.Q[kept], remap[s.ci[rows]]
        for f in _ROWS_CAMERA if s.is_camera else _ROWS_LIDAR:
            setattr(n, f, getattr(s, f)[rows])
        if not s.is_camera:
            finish_lidar(n)
        sensors.append(n)
    gone = [c for i, c in enumerate(problem.collections) if not used[i]]
    dropped = dict(problem.dropped)
    dropped.update({c: reason for c in gone})
    out = Problem([problem.collections[i] for i in kept], sensors, problem.pattern, problem.pattern_name,
                  problem.pattern_fixed, problem.W[kept], problem.world_link, problem.anchored_sensor,
                  problem.options, dropped)
    out.layout = Layout(out)
    return out, kept


def sliced_state(state, kept, pattern_fixed):
    """A copy of ``state`` with only the pattern poses of the ``kept`` collections."""
    out = state.copy()
    if not pattern_fixed:
        out.B = out.B[kept]
    return out


def detection_counts(problem):
    """{sensor: number of collections with a detection of it}."""
    return {s.name: int(len(np.unique(s.ci))) for s in problem.sensors}
