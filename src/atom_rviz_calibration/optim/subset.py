"""A problem without some collection x sensor detections (what outlier rejection drops).

The measurements are sliced out of the already built problem (nothing is read again); a view
(collection x pattern) left with no detection is removed with its pattern pose, and a collection
left with no view is removed. Pure numpy.
"""
import copy

import numpy as np

from .problem import Problem
from .sensors import finish_lidar

_ROWS_CAMERA = ("X", "uv")
_ROWS_LIDAR = ("points", "is_limit", "limit_offset")


def without(problem, pairs, reason="rejected as an outlier"):
    """``(new problem, kept)``: ``problem`` without the detections ``pairs``.

    Parameters
    ----------
    problem : Problem
    pairs : iterable of (collection key, sensor name) or (collection key, pattern name, sensor name)
    reason : str
        Recorded in ``dropped`` for a collection that loses every detection.

    Returns
    -------
    Problem
        Sharing nothing mutable with ``problem`` (its sensors are copies).
    kept : ndarray of int
        Indices (into ``problem.views``) of the views kept, to slice a state's pattern poses with.
    """
    from .state import Layout  # noqa: PLC0415
    drop = {}
    for pair in pairs:
        c, pattern, name = (pair[0], None, pair[1]) if len(pair) == 2 else pair
        drop.setdefault(name, set()).add(problem.view_index(c, pattern))
    masks, used = {}, np.zeros(len(problem.views), bool)
    for s in problem.sensors:
        masks[s.name] = ~np.isin(s.ci, sorted(drop.get(s.name, ())))
        used[np.unique(s.ci[masks[s.name]])] = True
    kept = np.flatnonzero(used)
    cols = np.unique(problem.views[kept, 0])
    cmap = np.full(len(problem.collections), -1)
    cmap[cols] = np.arange(len(cols))
    remap = np.full(len(problem.views), -1)
    remap[kept] = np.arange(len(kept))
    sensors = []
    for s in problem.sensors:
        n = copy.copy(s)
        rows = masks[s.name]
        n.chain, n.ci = s.chain.take(cols), remap[s.ci[rows]]
        for f in _ROWS_CAMERA if s.is_camera else _ROWS_LIDAR:
            setattr(n, f, getattr(s, f)[rows])
        if not s.is_camera:
            finish_lidar(n)
        sensors.append(n)
    patterns = []
    for p in problem.patterns:
        q = copy.copy(p)
        q.chain = p.chain.take(cols)
        q.recorded = None if p.recorded is None else p.recorded[cols]
        patterns.append(q)
    gone = [c for i, c in enumerate(problem.collections) if cmap[i] < 0]
    dropped = dict(problem.dropped)
    dropped.update({c: reason for c in gone})
    views = np.column_stack([cmap[problem.views[kept, 0]], problem.views[kept, 1]]).astype(int)
    out = Problem([problem.collections[i] for i in cols], sensors, patterns, views, problem.world_link,
                  problem.anchored_sensor, problem.options, problem.joints, problem.tfs, dropped)
    out.layout = Layout(out)
    return out, kept


def sliced_state(state, kept, pattern_fixed=False):
    """A copy of ``state`` with only the pattern poses of the ``kept`` views (``pattern_fixed``
    is accepted for older callers; every view holds its pose)."""
    out = state.copy()
    out.B = out.B[kept]
    return out


def detection_counts(problem):
    """{sensor: number of views with a detection of it}."""
    return {s.name: int(len(np.unique(s.ci))) for s in problem.sensors}
