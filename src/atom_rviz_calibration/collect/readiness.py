"""Whether a save would be accepted now, per sensor and as a whole, and which messages it would use.

The save rules, from the frame buffers (see :mod:`.buffer`):

- every sensor has a message, and its newest is at most ``max_duration_between_msgs`` older than
  the newest sensor's (*fresh*);
- every sensor whose newest labelled message detects the pattern has stood still over the last
  ``window`` seconds (*still*, see :mod:`.still`); a sensor that does not detect it does not veto;
- at least one sensor detects the pattern;
- one message per sensor can be found whose stamps lie within ``max_duration_between_msgs``:
  the set with the smallest spread (ties: the newest) among each still sensor's messages taken
  after it had been still for ``window`` seconds.

Pure Python; never imports rospy.
"""
import math

from ..config import MODALITIES
from .buffer import match
from .still import STILL_M, STILL_PX, STILL_WINDOW, detection, judge

LABELLED_MODALITIES = tuple(MODALITIES)  # every modality is labelled (cameras, depth, LiDARs)


class Tolerances:
    """Stillness tolerances: ``px`` (cameras, px), ``m`` (LiDARs, m) per frame; ``window`` (s)."""

    def __init__(self, px=STILL_PX, m=STILL_M, window=STILL_WINDOW):
        self.px, self.m, self.window = float(px), float(m), float(window)

    def of(self, units):
        return self.px if units == "px" else self.m


class SensorState:
    """One sensor's readiness: ``detected``, ``still``, ``fresh`` (bools), ``reason`` ("" when all
    three), ``motion`` (the :class:`~.still.Stillness` state, "" when not judged)."""

    def __init__(self, detected=False, still=False, fresh=False, reason="", motion=""):
        self.detected, self.still, self.fresh, self.reason, self.motion = detected, still, fresh, reason, motion


class Plan:
    """What a save would do now.

    Attributes
    ----------
    states : dict
        ``{sensor: SensorState}``.
    chosen : dict or None
        ``{sensor: Frame}``: the messages of the collection (None when a save would be refused).
    spread : float or None
        Their stamp spread, s.
    problems : list of str
        Why a save would be refused (empty: it would be accepted).
    """

    def __init__(self, states, chosen, spread, problems):
        self.states, self.chosen, self.spread, self.problems = states, chosen, spread, problems

    @property
    def ready(self):
        return not self.problems

    @property
    def moving(self):
        """True when some sensor's detection moves (ends an auto-save still period)."""
        return any(st.motion == "moving" for st in self.states.values())

    def message(self):
        """One line: ``ready to save`` (+ sensors that do not detect) or ``not ready: <reasons>``."""
        if self.ready:
            quiet = [f"{s}: {st.reason}" for s, st in self.states.items() if st.reason]
            return "ready to save" + (f" ({'; '.join(quiet)})" if quiet else "")
        return "not ready: " + "; ".join(self.problems[:3]) + (f"; ... ({len(self.problems) - 3} more)"
                                                             if len(self.problems) > 3 else "")


def plan(snapshot, sensors, max_duration, tol, extra_problems=()):
    """The :class:`Plan` of a save from a buffer snapshot.

    Parameters
    ----------
    snapshot : dict
        ``{sensor: [Frame, ...]}`` oldest first (:meth:`FrameBuffer.snapshot`).
    sensors : dict
        The config's ``sensors`` (``modality``, ``topic_name``), in config order.
    max_duration : float or None
        ``max_duration_between_msgs``, s (None or <= 0: no limit).
    tol : Tolerances
    extra_problems : list of str
        Problems found elsewhere (e.g. no CameraInfo yet), refused with the rest.
    """
    limit = max_duration if max_duration is not None and max_duration > 0 else None
    newest = {s: f[-1].stamp for s, f in snapshot.items() if f}
    ref = max(newest, key=newest.get) if newest else None
    states, problems, candidates, any_detected = {}, list(extra_problems), {}, False
    for s, cfg in sensors.items():
        frames = snapshot.get(s) or []
        if not frames:
            msg = f"no message yet on {cfg.get('topic_name', '?')}"
            states[s] = SensorState(reason=msg)
            problems.append(f"{msg} (sensor {s})")
            continue
        dt = newest[ref] - newest[s]
        if limit is not None and dt > limit:
            states[s] = SensorState(reason=f"newest message {dt:.2f} s older than {ref}'s")
            problems.append(f"{s} message {dt:.2f} s older than {ref} (max_duration_between_msgs = {limit:g} s)")
            continue
        items = [f.item for f in frames if f.item is not None]
        last = items[-1] if items else None
        labelled = cfg.get("modality") in LABELLED_MODALITIES
        if labelled and last is None:
            states[s] = SensorState(fresh=True, reason="labelling its first message")
            problems.append(f"{s}: no message labelled yet")
            continue
        if last is None or detection(last) is None:
            reason = (next(iter(last.extra.get("reasons", {}).values()), "") if last is not None else "") \
                or "pattern not detected"
            states[s] = SensorState(fresh=True, reason=reason if labelled else "")
            candidates[s] = frames
            continue
        any_detected = True
        st = judge(items, last.stamp - tol.window, tol.px, tol.m)
        if st.state != "still":
            reason = st.describe(tol.of(st.units))
            states[s] = SensorState(detected=True, fresh=True, reason=reason, motion=st.state)
            problems.append(f"{s}: {reason}")
            continue
        states[s] = SensorState(detected=True, still=True, fresh=True, motion=st.state)
        start = st.since + tol.window if math.isfinite(st.since) else -math.inf
        candidates[s] = [f for f in frames if f.stamp >= start - 1e-9]
    if not problems and not any_detected and any(c.get("modality") in LABELLED_MODALITIES for c in sensors.values()):
        problems.append("no sensor detects the pattern")
    chosen = spread = None
    if not problems:
        chosen, spread = match(candidates, limit)
        if chosen is None:
            problems.append(f"no set of messages within max_duration_between_msgs = {limit:g} s (the closest "
                            f"are {spread:.3f} s apart)")
    return Plan(states, chosen, spread, problems)


def readiness_fields(p, sensors, auto_save):
    """The ``CollectReadiness`` message's fields (a dict) from a :class:`Plan`."""
    order = list(sensors)
    st = [p.states[s] for s in order]
    return {"sensors": order, "detected": [x.detected for x in st], "still": [x.still for x in st],
            "fresh": [x.fresh for x in st], "reasons": [x.reason for x in st], "ready": p.ready,
            "auto_save": bool(auto_save), "message": p.message()}
