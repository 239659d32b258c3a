"""Whether a sensor's detection stands still: frame-to-frame motion of its corners or board centre.

A camera's detection moves by the largest displacement of a corner (matched by id) between two
consecutive labelled frames, in pixels; a LiDAR's by the distance between the board centres its
labeller found, in metres. A sensor is *still* over a window of stamps when every pair of
consecutive detected frames in it (plus the detected frame just before it) moved at most the
tolerance. Pure Python (numpy); never imports rospy.
"""
import math

import numpy as np

#: Default tolerances (collect_data parameters ``~still_px``, ``~still_m``, ``~still_window``).
STILL_PX = 1.0
STILL_M = 0.01
STILL_WINDOW = 0.5


def detection(item):
    """``("px", {id: (2,) array})``, ``("m", (3,) array)`` or None of a :class:`Labelled` (first pattern).

    None when the pattern is not detected (or the sensor's labels carry no position, e.g. depth).
    """
    if item is None or not item.labels:
        return None
    label = next(iter(item.labels.values()))
    if not label.get("detected"):
        return None
    if "centre" in item.extra:
        return "m", np.asarray(item.extra["centre"], dtype=float).ravel()[:3]
    idxs = label.get("idxs") or []
    if idxs and isinstance(idxs[0], dict):
        return "px", {p["id"]: np.array([p["x"], p["y"]], dtype=float) for p in idxs}
    return None


def displacement(a, b):
    """How far detection ``b`` moved from ``a`` (see :func:`detection`): px or m; inf when nothing
    can be compared (no common corner, or different kinds)."""
    if a[0] != b[0]:
        return math.inf
    if a[0] == "m":
        return float(np.linalg.norm(a[1] - b[1]))
    ids = a[1].keys() & b[1].keys()
    if not ids:
        return math.inf
    d = np.array([a[1][i] for i in ids]) - np.array([b[1][i] for i in ids])
    return float(np.max(np.linalg.norm(d, axis=1)))


class Stillness:
    """One sensor's stillness over a window.

    Attributes
    ----------
    state : str
        ``"still"``, ``"moving"``, ``"unknown"`` (fewer than two detected frames to compare) or
        ``"undetected"`` (no detected frame in the window).
    moved : float or None
        Largest frame-to-frame motion in the window, ``units``.
    units : str or None
        ``"px"`` (cameras) or ``"m"`` (LiDARs).
    since : float
        Stamp (s) from which the sensor has been still without a break, as far as its frames
        tell (``-inf``: still in every frame it has).
    """

    def __init__(self, state, moved=None, units=None, since=-math.inf):
        self.state, self.moved, self.units, self.since = state, moved, units, since

    def describe(self, tolerance):
        """A short reason a person can act on ("" when still)."""
        if self.state == "moving":
            what = "corners" if self.units == "px" else "board centre"
            return (f"moving ({what} moved {self.moved:.{1 if self.units == 'px' else 3}f} {self.units} between frames, "
                    f"more than {tolerance:g} {self.units})")
        if self.state == "unknown":
            return "only one frame with the pattern so far (cannot tell whether it stands still)"
        if self.state == "undetected":
            return "pattern not detected"
        return ""


def judge(items, since, px_tol=STILL_PX, m_tol=STILL_M):
    """Stillness of one sensor from its labelled frames.

    Parameters
    ----------
    items : list of Labelled
        The sensor's labelled frames, oldest first.
    since : float
        Start of the window (stamp, s); the window runs to the newest frame.
    px_tol, m_tol : float
        Largest frame-to-frame motion that counts as still: pixels (cameras), metres (LiDARs).

    Returns
    -------
    Stillness
    """
    dets = [(i.stamp, detection(i)) for i in items]
    dets = [(t, d) for t, d in dets if d is not None]
    if not dets:
        return Stillness("undetected")
    units = dets[-1][1][0]
    tol = px_tol if units == "px" else m_tol
    start, window = -math.inf, []
    for (_, a), (tb, b) in zip(dets, dets[1:]):  # each pair of consecutive detected frames
        d = displacement(a, b)
        if d > (px_tol if b[0] == "px" else m_tol):
            start = tb
        if tb >= since:
            window.append(d)
    if dets[-1][0] < since:
        return Stillness("undetected", units=units, since=start)
    if not window:
        return Stillness("unknown", units=units, since=start)
    worst = max(window)
    return Stillness("moving" if worst > tol else "still", worst, units, start)


class AutoSaver:
    """Says when to save by itself: once per still period, after ``still_time`` seconds of it.

    A still period starts when no sensor is moving and lasts until one moves; a detection that
    flickers on or off (state unknown or undetected) neither ends it nor allows a second save in
    it. Time is the newest message stamp (s); time running back starts over.
    """

    def __init__(self, still_time):
        self.still_time = float(still_time)
        self._since, self._armed, self._last = None, True, None

    def update(self, t, moving, ready):
        """Feed one tick: ``moving`` (some sensor moving), ``ready`` (a save would be accepted).

        Returns True when a collection should be saved now.
        """
        if self._last is not None and t < self._last:
            self._since, self._armed = None, True
        self._last = t
        if moving:
            self._since, self._armed = None, True
            return False
        if self._since is None:
            self._since = t
        if self._armed and ready and t - self._since >= self.still_time:
            self._armed = False
            return True
        return False
