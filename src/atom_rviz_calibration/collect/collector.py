"""Data collection core: label observations, keep the latest per sensor, save synchronised collections.

Pure Python (numpy + the labelling functions); never imports rospy. The node
``nodes/collect_data.py`` converts messages into :class:`Observation` objects, labels them on a
worker thread with :meth:`Collector.label`, and turns service calls into :meth:`Collector.save`.

Times are float seconds (message stamps); ``max_duration_between_msgs`` is in seconds.
"""
import threading

import numpy as np

from ..config import IMAGE_MODALITIES, LIDAR_MODALITIES
from ..errors import CollectError, DatasetError
from .labelling.camera import detect_corners
from .labelling.lidar2d import label_scan
from .labelling.lidar3d import label_cloud

#: Default LiDAR seed (sensor frame, metres) until the user moves the ``data_labeler`` marker.
DEFAULT_SEED = (2.0, 0.0, 0.0)
#: A message this many seconds older than its sensor's previous one means time jumped back.
TIME_JUMP = 1.0


class Observation:
    """One sensor message, converted to arrays.

    Attributes
    ----------
    sensor : str
    stamp : float
        Header stamp, seconds.
    header : dict
        ``{"stamp": {"secs", "nsecs"}, "frame_id"}``.
    payload : dict
        rgb/depth: ``image`` (h, w[, 3]) bgr8 / depth, ``encoding``, ``K`` (3, 3) or None, ``D``;
        lidar3d: ``fields`` {name: (n,) array} with at least x, y, z (metres), ``ring`` optional;
        lidar2d: ``scan`` (the dataset's inline LaserScan dict), ``ranges`` (n,) metres,
        ``angle_min``, ``angle_increment`` (rad), ``range_max``.
    """

    def __init__(self, sensor, stamp, header, payload):
        self.sensor, self.stamp, self.header, self.payload = sensor, float(stamp), header, payload


class Labelled:
    """An observation with its labels ``{pattern: label}`` (label dicts as in dataset.json)."""

    def __init__(self, obs, labels, extra=None):
        self.obs, self.labels, self.extra = obs, labels, extra or {}

    @property
    def stamp(self):
        return self.obs.stamp


def lidar_points(fields):
    """(n, 3) float metres from a ``fields`` dict with x, y, z."""
    return np.column_stack([np.asarray(fields[k], dtype=float) for k in "xyz"])


def summary_item(modality, label):
    """``"88 corners"`` / ``"756 points"`` / ``"not detected"`` for one label."""
    if not label.get("detected"):
        return "not detected"
    n = len(label.get("idxs", []))
    return f"{n} corners" if modality == "rgb" else f"{n} points"


def check_sync(stamps, max_duration, topics=None):
    """Problems that stop a collection: missing messages and messages too far apart.

    Parameters
    ----------
    stamps : dict
        ``{sensor: stamp seconds or None}`` (None: no message yet).
    max_duration : float
        ``max_duration_between_msgs``, seconds; None or <= 0 disables the check.
    topics : dict, optional
        ``{sensor: topic}``, named in the messages.

    Returns
    -------
    (reference sensor or None, list of str)
        The sensor with the newest message, and one sentence per problem (empty when fine).
    """
    topics = topics or {}
    problems = [f"no message yet on {topics.get(s, '?')} (sensor {s})" for s, t in stamps.items() if t is None]
    have = {s: t for s, t in stamps.items() if t is not None}
    if not have:
        return None, problems
    ref = max(have, key=lambda s: have[s])
    if max_duration is not None and max_duration > 0:
        for s, t in have.items():
            dt = have[ref] - t
            if dt > max_duration:
                problems.append(f"{s} message {dt:.2f} s older than {ref} "
                                f"(max_duration_between_msgs = {max_duration:g} s)")
    return ref, problems


class StillDetector:
    """Says when the labelled scene has stood still for ``still_time`` seconds, once per still period.

    The scene's signature is, per detected sensor, its corner pixels by id (rgb) or its board centre
    (LiDAR). The scene *moves* when a sensor seen both now and at the start of the still period
    moved more than ``px_tol`` pixels (a corner, compared by id) or ``m_tol`` metres (a centre), or
    when no sensor is common to both. A detection that flickers on or off while the rest stands
    still neither restarts the clock nor allows a second save in the same still period.
    """

    def __init__(self, still_time, px_tol=2.0, m_tol=0.03):
        self.still_time, self.px_tol, self.m_tol = float(still_time), float(px_tol), float(m_tol)
        self._anchor, self._since, self._armed = None, None, True

    def _moved(self, a, b):
        common = a.keys() & b.keys()
        if not common:
            return True
        for k in common:
            (ka, va), (kb, vb) = a[k], b[k]
            if ka != kb:
                return True
            if ka == "m":
                if np.linalg.norm(va - vb) > self.m_tol:
                    return True
                continue
            ids = va.keys() & vb.keys()
            if not ids:
                return True
            d = np.array([va[i] for i in ids]) - np.array([vb[i] for i in ids])
            if np.max(np.linalg.norm(d, axis=1)) > self.px_tol:
                return True
        return False

    def update(self, t, signature):
        """Feed the scene at time ``t`` (seconds); True when a collection should be saved now.

        ``signature``: ``{sensor: ("px", {corner id: (x, y)}) | ("m", ndarray (3,))}`` of the
        detected sensors (see :func:`signature`).
        """
        if not signature:
            return False
        if self._anchor is None or t < self._since or self._moved(self._anchor, signature):  # (time jumped back)
            self._anchor, self._since, self._armed = signature, t, True
            return False
        self._anchor = {**self._anchor, **{k: v for k, v in signature.items() if k not in self._anchor}}
        if self._armed and t - self._since >= self.still_time:
            self._armed = False
            return True
        return False


def signature(latest):
    """The :class:`StillDetector` signature of ``{sensor: Labelled}`` (first pattern's labels)."""
    sig = {}
    for s, item in latest.items():
        label = next(iter(item.labels.values()), {})
        if not label.get("detected"):
            continue
        if "centre" in item.extra:
            sig[s] = ("m", np.asarray(item.extra["centre"], dtype=float).ravel()[:3])
        elif label.get("idxs") and isinstance(label["idxs"][0], dict):
            sig[s] = ("px", {p["id"]: np.array([p["x"], p["y"]]) for p in label["idxs"]})
    return sig


class Collector:
    """Latest labelled message per sensor, LiDAR seeds, and the save logic.

    Parameters
    ----------
    sensors : dict
        The config's ``sensors`` (normalised): ``{name: {link, parent_link, child_link, topic_name, modality}}``.
    patterns : dict
        ``{pattern name: patterns.Pattern}``.
    max_duration : float
        ``max_duration_between_msgs``, seconds.
    store : dataset.DatasetStore
    chains : dict
        ``{sensor: [(parent, child), ...]}`` whose transforms every collection stores (the sensor's
        chain from the world link, plus any extra such as the pattern's).
    extra_transforms : list of (parent, child), optional
        Looked up too, but skipped (not an error) when TF does not have them (e.g. the pattern).
    """

    def __init__(self, sensors, patterns, max_duration, store, chains, extra_transforms=()):
        self.sensors, self.patterns = sensors, patterns
        self.max_duration = max_duration
        self.store, self.chains, self.extra_transforms = store, chains, list(extra_transforms)
        self.lock = threading.Lock()        # serialises saves and deletes
        self._latest_lock = threading.Lock()
        self._latest = {}
        self.seeds = {s: np.array(DEFAULT_SEED, dtype=float) for s, c in sensors.items()
                      if c["modality"] in LIDAR_MODALITIES}

    # ------------------------------------------------------------------------------ labelling
    def set_seed(self, sensor, xyz):
        """Move ``sensor``'s LiDAR seed to ``xyz`` (3,) metres, its data frame."""
        if sensor not in self.seeds:
            raise CollectError(f"'{sensor}' is not a LiDAR sensor (LiDARs: {', '.join(self.seeds) or 'none'})")
        xyz = np.asarray(xyz, dtype=float).ravel()
        if xyz.shape != (3,) or not np.all(np.isfinite(xyz)):
            raise CollectError(f"seed of '{sensor}' must be 3 finite numbers, got {xyz.tolist()}")
        self.seeds[sensor] = xyz

    def label(self, obs):
        """Label one observation for every pattern; moves the LiDAR seed to the found centre."""
        modality = self.sensors[obs.sensor]["modality"]
        labels, extra, p = {}, {}, obs.payload
        for name, pattern in self.patterns.items():
            if modality == "rgb":
                r = detect_corners(p["image"], pattern, p.get("K"), p.get("D"))
                labels[name] = {"detected": bool(r["detected"]), "idxs": r["idxs"]}
            elif modality == "lidar3d":
                f = p["fields"]
                r = label_cloud(lidar_points(f), f.get("ring"), self.seeds[obs.sensor], pattern)
                labels[name] = {k: r[k] for k in ("detected", "idxs", "idxs_limit_points")}
            elif modality == "lidar2d":
                r = label_scan(p["ranges"], p["angle_min"], p["angle_increment"], self.seeds[obs.sensor],
                               pattern, range_max=p.get("range_max"))
                labels[name] = {k: r[k] for k in ("detected", "idxs", "idxs_limit_points")}
            else:  # depth: stored, not labelled by this package yet
                r = {"detected": False}
                labels[name] = {"detected": False, "idxs": [], "idxs_limit_points": []}
            if modality in LIDAR_MODALITIES and r.get("detected"):
                extra["centre"] = np.asarray(r["centre"], dtype=float)[:3]
                self.seeds[obs.sensor] = extra["centre"].copy()
        return Labelled(obs, labels, extra)

    def update(self, item):
        """Keep ``item`` as the sensor's latest labelled message.

        When time jumps back by more than :data:`TIME_JUMP` seconds (a bag played with ``--loop``,
        a restarted simulator), every other sensor's message is from the "future" and is dropped,
        so the sync check compares messages of the same pass.
        """
        with self._latest_lock:
            old = self._latest.get(item.obs.sensor)
            if old is not None and item.stamp < old.stamp - TIME_JUMP:
                self._latest.clear()
            self._latest[item.obs.sensor] = item

    def latest(self):
        """``{sensor: Labelled}`` snapshot."""
        with self._latest_lock:
            return dict(self._latest)

    # ------------------------------------------------------------------------------ saving
    def _entry(self, item, side_files):
        s, modality, p = item.obs.sensor, self.sensors[item.obs.sensor]["modality"], item.obs.payload
        if modality in IMAGE_MODALITIES:
            img = p["image"]
            name = f"{s}_{{key}}.png"
            side_files[name] = img
            return {"header": item.obs.header, "height": int(img.shape[0]), "width": int(img.shape[1]),
                    "encoding": p.get("encoding", "bgr8"), "is_bigendian": 0, "data_file": name}
        if modality == "lidar3d":
            f = p["fields"]
            name = f"{s}_{{key}}.pcd"
            side_files[name] = {k: np.asarray(v) for k, v in f.items()}
            return {"header": item.obs.header, "height": 1, "width": int(len(f["x"])),
                    "fields": list(f), "is_dense": True, "data_file": name}
        return dict(p["scan"], header=item.obs.header)

    def _transforms(self, lookup, stamp):
        out, problems = {}, []
        pairs = list(dict.fromkeys(pc for chain in self.chains.values() for pc in chain))
        for parent, child, required in [(a, b, True) for a, b in pairs] + \
                [(a, b, False) for a, b in self.extra_transforms]:
            try:
                trans, quat = lookup(parent, child, stamp, optional=not required)
            except Exception as exc:  # tf2 raises several types; any of them means "not available"
                if required:
                    problems.append(f"no transform {parent} -> {child} at t = {stamp:.3f} s ({exc})")
                continue
            out[f"{parent}-{child}"] = {"trans": [float(v) for v in trans], "quat": [float(v) for v in quat],
                                        "parent": parent, "child": child}
        return out, problems

    def sync_problems(self):
        """``(reference sensor, problems)`` of the latest labelled messages (see :func:`check_sync`)."""
        latest = self.latest()
        stamps = {s: (latest[s].stamp if s in latest else None) for s in self.sensors}
        return check_sync(stamps, self.max_duration, {s: c.get("topic_name", "?") for s, c in self.sensors.items()})

    def save(self, lookup, joints):
        """Store one collection from the latest labelled messages.

        Parameters
        ----------
        lookup : callable
            ``(parent, child, stamp seconds, optional=bool) -> (trans (3,), quat (4,))``; raises when
            unavailable (at once, for an optional transform TF has never had).
        joints : dict
            ``{joint: {"position": float}}`` at (about) the reference stamp.

        Returns
        -------
        (bool, str)
            Success and a message a person can act on.
        """
        with self.lock:
            latest = self.latest()
            stamps = {s: (latest[s].stamp if s in latest else None) for s in self.sensors}
            topics = {s: c.get("topic_name", "?") for s, c in self.sensors.items()}
            ref, problems = check_sync(stamps, self.max_duration, topics)
            if problems:
                return False, "not saved: " + "; ".join(problems)
            transforms, problems = self._transforms(lookup, latest[ref].stamp)
            if problems:
                return False, "not saved: " + "; ".join(problems)
            data, labels, side_files = {}, {name: {} for name in self.patterns}, {}
            for s in self.sensors:
                item = latest[s]
                data[s] = self._entry(item, side_files)
                for name, label in item.labels.items():
                    labels[name][s] = label
            try:
                key = self.store.add_collection(data, labels, transforms, joints, side_files)
            except (DatasetError, OSError) as exc:
                return False, f"not saved: {exc}"
            first = next(iter(self.patterns))
            parts = [f"{s}: {summary_item(self.sensors[s]['modality'], labels[first][s])}" for s in self.sensors]
            return True, f"saved collection {key} ({', '.join(parts)})"

    def delete(self, name):
        """Delete collection ``name`` ("001"); (success, message)."""
        with self.lock:
            name = (name or "").strip()
            if not name:
                return False, "no collection name given (expected a zero-padded key such as '001')"
            if name.isdigit() and len(name) < 3:
                return False, (f"collection '{name}' does not exist: names are zero-padded, "
                               f"did you mean '{int(name):03d}'?")
            try:
                self.store.delete_collection(name)
            except DatasetError as exc:
                return False, str(exc)
            return True, f"deleted collection {name} ({len(self.store)} left)"
