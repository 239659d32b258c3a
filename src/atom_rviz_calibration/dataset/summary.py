"""What the Collect Data tree shows of each collection, kept in memory and answered incrementally.

A row is ``{"key": "005", "stamp": 1734.2, "sensors": {sensor: status}, "complete": bool,
"points": {sensor: n}}``: ``status`` is ``detected``, ``partial`` (a camera saw fewer corners than
the first pattern has), ``not_detected`` or ``no_data`` (no message of that sensor in the
collection), for the first pattern of the collection's labels; ``points`` counts its ``idxs``;
``complete`` is every sensor detected (partly or fully). Pure Python; never imports rospy.
"""
import bisect
import json

__all__ = ["Summary", "label_facts", "row_from_facts", "summary_row"]

DETECTED, PARTIAL, NOT_DETECTED, NO_DATA = "detected", "partial", "not_detected", "no_data"


def _stamp(data):
    """The newest header stamp of a collection's messages, seconds (0.0 when none has one)."""
    newest = 0.0
    for entry in data.values():
        stamp = entry.get("header", {}).get("stamp") if isinstance(entry, dict) and \
            isinstance(entry.get("header"), dict) else None
        if isinstance(stamp, dict):
            secs, nsecs = stamp.get("secs", 0), stamp.get("nsecs", 0)
            if isinstance(secs, (int, float)) and isinstance(nsecs, (int, float)):
                newest = max(newest, float(secs) + 1e-9 * float(nsecs))
    return newest


def label_facts(collection):
    """What a summary row needs of a collection: ``(stamp s, first pattern, {sensor: (detected, n idxs)},
    sensors with data)``; small, so it can be kept while the sections it is judged against are read."""
    data = collection.get("data") if isinstance(collection.get("data"), dict) else {}
    labels = collection.get("labels") if isinstance(collection.get("labels"), dict) else {}
    first = next(iter(labels), None)
    per_sensor = labels.get(first) if isinstance(labels.get(first), dict) else {}
    seen = {}
    for name, label in per_sensor.items():
        if isinstance(label, dict):
            idxs = label.get("idxs")
            seen[name] = (label.get("detected") is True, len(idxs) if isinstance(idxs, list) else 0)
    return _stamp(data), first, seen, frozenset(data)


def row_from_facts(key, facts, sensors, patterns):
    """The summary row of a collection from its :func:`label_facts`.

    Parameters
    ----------
    key : str
    facts : tuple
        :func:`label_facts` of the collection.
    sensors : dict
        The dataset's ``sensors`` section (the row has a status for each, in its order).
    patterns : dict
        The ``patterns`` section (``corners`` of each: a camera seeing fewer is ``partial``).
    """
    stamp, first, seen, with_data = facts
    pattern = patterns.get(first) if isinstance(patterns, dict) else None
    corners = pattern.get("corners") if isinstance(pattern, dict) else None
    n_corners = len(corners) if isinstance(corners, list) else 0
    status, points = {}, {}
    for name, sensor in sensors.items():
        detected, n = seen.get(name, (False, 0))
        points[name] = n
        if name not in with_data:
            status[name] = NO_DATA
        elif not detected or n == 0:
            status[name] = NOT_DETECTED
        elif isinstance(sensor, dict) and sensor.get("modality") == "rgb" and n < n_corners:
            status[name] = PARTIAL
        else:
            status[name] = DETECTED
    return {"key": key, "stamp": round(stamp, 6), "sensors": status,
            "complete": bool(status) and all(s in (DETECTED, PARTIAL) for s in status.values()), "points": points}


def summary_row(key, collection, sensors, patterns):
    """The summary row of one (checked) collection (see :func:`row_from_facts`)."""
    return row_from_facts(key, label_facts(collection), sensors, patterns)


class Summary:
    """Rows of every collection plus the log of changes, so a client can ask for what changed.

    The revision is the store's journal sequence number: one more per save or delete. Changes
    are remembered from ``first`` (the revision when the store opened) on.
    """

    def __init__(self, first=0):
        self.first = first
        self._rows, self._full = {}, None  # _full: the JSON list of every row, until the next change
        self._log_seq, self._log_key = [], []

    def set(self, key, row, revision=None):
        """Add or replace ``key``'s row (a dict); ``revision`` logs it as a change."""
        self._rows[key] = json.dumps(row, separators=(",", ":"))
        self._full = None
        if revision is not None:
            self._log(key, revision)

    def remove(self, key, revision=None):
        self._rows.pop(key, None)
        self._full = None
        if revision is not None:
            self._log(key, revision)

    def _log(self, key, revision):
        self._log_seq.append(revision)
        self._log_key.append(key)

    def answer(self, since, revision, order):
        """The GetSummary answer as a dict.

        Parameters
        ----------
        since : int
            The client's revision (0: everything).
        revision : int
            The current revision.
        order : callable
            ``keys -> keys`` in collection order.

        Returns
        -------
        dict
            ``revision``, ``n_collections``, ``full``, ``rows_json`` (JSON list text), ``removed``.
        """
        full = since <= 0 or since < self.first or since > revision
        if full:
            if self._full is None:
                self._full = "[" + ",".join(self._rows[k] for k in order(self._rows)) + "]"
            return {"revision": revision, "n_collections": len(self._rows), "full": True,
                    "rows_json": self._full, "removed": []}
        else:
            changed = set(self._log_key[bisect.bisect_right(self._log_seq, since):])
            keys = order(k for k in changed if k in self._rows)
            removed = order(k for k in changed if k not in self._rows)
        return {"revision": revision, "n_collections": len(self._rows), "full": full,
                "rows_json": "[" + ",".join(self._rows[k] for k in keys) + "]", "removed": removed}
