"""The incremental, thread-safe dataset store the collect_data node writes through."""
import copy
import datetime
import getpass
import json
import os
import threading

import numpy as np

from ..errors import DatasetError
from . import file as ds
from .atom_keys import complete as complete_atom_keys
from .file import MAX_DEPTH, too_deep
from .check import check_collection
from .files import check_side_file_name, write_image, write_pcd
from .sections import got
from .selection import describe_keys

__all__ = ["DatasetStore"]

KEY_PLACEHOLDER = "{key}"


def _user():
    try:
        return getpass.getuser()
    except Exception:  # no passwd entry (containers): not worth failing a save for
        return "unknown"


class DatasetStore:
    """A dataset folder that collections are added to and deleted from, one atomic save each.

    Parameters
    ----------
    folder : str
        Dataset folder (created if missing). An existing ``dataset.json`` in it is loaded, so
        restarting the node never loses collections; a corrupt one raises rather than being
        overwritten.
    config_data : dict
        Normalised config (``CalibrationConfig.data``), stored as ``calibration_config``.
    sensors : dict
        The dataset's ``sensors`` section (docs/dataset.md). Merged over the loaded one, so
        sensors of old collections stay described.
    patterns : dict, optional
        The ``patterns`` section (pattern geometry).

    Notes
    -----
    All methods take one re-entrant lock (``store.lock``); side files and the JSON are written
    while it is held, so concurrent service calls are serialised. Keys are never reused within one
    store: after deleting "007" the next key is still max + 1.
    """

    def __init__(self, folder, config_data, sensors, patterns=None):
        if not isinstance(folder, str) or not folder or "\x00" in folder:
            raise DatasetError(f"dataset folder: expected a path, got {got(folder)}")
        self.folder = os.path.abspath(folder)
        try:
            os.makedirs(self.folder, exist_ok=True)
            self._remove_stale_temp_files()
        except OSError as exc:
            what = "is not a folder" if isinstance(exc, (FileExistsError, NotADirectoryError)) else \
                f"cannot be created or read ({exc.strerror or exc})"
            raise DatasetError(f"dataset folder {self.folder} {what}") from None
        if not os.access(self.folder, os.W_OK | os.X_OK):
            raise DatasetError(f"dataset folder {self.folder} is not writable")
        self.path = os.path.join(self.folder, ds.DATASET_FILE)
        self.lock = threading.RLock()
        if os.path.exists(self.path):
            dataset = ds.load_dataset(self.path)
            dataset["sensors"] = {**dataset["sensors"], **copy.deepcopy(sensors)}
        else:
            dataset = {"_metadata": {}, "sensors": copy.deepcopy(sensors), "collections": {}}
        dataset["calibration_config"] = json.loads(ds.dumps(config_data))
        if patterns is not None:
            dataset["patterns"] = json.loads(ds.dumps(patterns))
        dataset.setdefault("patterns", {})
        self._dataset = dataset
        self._next = max((int(k) + 1 for k in dataset["collections"]), default=0)

    def _remove_stale_temp_files(self):
        """Temp files of a writer killed mid-save (``.<name>.<random>.tmp``, ``dataset.json.bak.*.tmp``).
        One store owns a folder, so any found at start-up are garbage; the real files are intact."""
        for name in os.listdir(self.folder):
            if name.endswith(".tmp") and (name.startswith(".") or name.startswith(ds.DATASET_FILE + ".bak.")):
                _remove(os.path.join(self.folder, name))

    # ------------------------------------------------------------------------------ reading
    def keys(self):
        """Collection keys, in order."""
        with self.lock:
            return sorted(self._dataset["collections"], key=lambda k: (len(k), k))

    def next_key(self):
        """The key the next :meth:`add_collection` will use (hold ``store.lock`` to rely on it)."""
        with self.lock:
            return ds.collection_key(self._next)

    def to_json(self):
        """The whole dataset as JSON text (what GetDataset returns).

        ``_metadata.dataset_file`` is the absolute path of dataset.json, so a client (the panel's
        Calibration tab) can pass it to ``calibrate -json``; the file on disk does not store it.
        """
        with self.lock:
            shown = dict(self._dataset)
            shown["_metadata"] = {**self._dataset.get("_metadata", {}), "dataset_file": self.path}
            return ds.dumps(shown)

    @property
    def dataset(self):
        """dict: a deep copy of the dataset (safe to use while other threads add collections)."""
        with self.lock:
            return copy.deepcopy(self._dataset)

    def __len__(self):
        with self.lock:
            return len(self._dataset["collections"])

    # ------------------------------------------------------------------------------ writing
    def save(self):
        """Write dataset.json now (atomic, with backup); :meth:`add_collection` calls it."""
        with self.lock:
            meta = self._dataset.setdefault("_metadata", {})
            meta.update(version=ds.DATASET_VERSION, generator="atom_rviz_calibration", user=_user(),
                        date=datetime.datetime.now().isoformat(timespec="seconds"),
                        collections_count=len(self._dataset["collections"]))
            complete_atom_keys(self._dataset)  # the keys ATOM's tools read (dataset/atom_keys.py)
            return ds.save_dataset(self._dataset, self.path)

    def _referenced_files(self, exclude=None):
        return {e.get("data_file") for k, c in self._dataset["collections"].items() if k != exclude
                for e in c.get("data", {}).values() if isinstance(e, dict) and e.get("data_file")}

    def _prepare(self, key, data, labels, transforms, joints, side_files):
        """The collection as plain JSON data with ``{key}`` substituted, and its side files."""
        for what, value, kind in (("data", data, "{sensor: message}"), ("labels", labels, "{pattern: {sensor: label}}"),
                                  ("transforms", transforms, "{'parent-child': {trans, quat}}"),
                                  ("joints", joints or {}, "{joint: {position}}"),
                                  ("side_files", side_files or {}, "{file name: array}")):
            if not isinstance(value, dict):
                raise DatasetError(f"collection '{key}': {what}: expected {kind}, got {got(value)}")
        data = {s: _finite_scan(e) for s, e in data.items()}
        try:
            collection = json.loads(ds.dumps({"data": data, "labels": labels,
                                              "transforms": transforms, "joints": joints or {}}))
        except DatasetError as exc:  # NaN or a non-JSON value, named by key
            raise DatasetError(f"collection '{key}': {exc}") from None
        deep = too_deep(collection)
        if deep:
            raise DatasetError(f"collection '{key}': {deep} is nested more than {MAX_DEPTH} levels deep")
        for entry in collection["data"].values():
            if isinstance(entry, dict) and isinstance(entry.get("data_file"), str):
                entry["data_file"] = entry["data_file"].replace(KEY_PLACEHOLDER, key)
        files = {str(name).replace(KEY_PLACEHOLDER, key): value
                 for name, value in (side_files or {}).items()}
        return collection, files

    def add_collection(self, data, labels, transforms, joints=None, side_files=None):
        """Add one collection; side files are written first, then dataset.json (atomically).

        Parameters
        ----------
        data : dict
            ``{sensor: message dict}``; image/cloud entries name their side file in ``data_file``.
        labels : dict
            ``{pattern: {sensor: {detected, idxs, ...}}}``.
        transforms : dict
            ``{"parent-child": {trans, quat, parent, child}}``.
        joints : dict, optional
            ``{joint: {position}}``.
        side_files : dict, optional
            ``{filename: ndarray (image -> .png, float32 depth -> .tiff) | dict of arrays
            (cloud -> .pcd)}``. The text
            ``{key}`` in file names (here and in ``data_file``) is replaced by the new key, e.g.
            ``"hand_camera_{key}.png"``. Non-finite LaserScan ``ranges`` are stored as 0.0.

        Returns
        -------
        str
            The new collection's key.

        Raises
        ------
        DatasetError
            Invalid content (naming the key at fault), a side file that is missing, clashes with
            another collection's, or cannot be written. The store is then unchanged.
        """
        with self.lock:
            key = ds.collection_key(self._next)
            collection, files = self._prepare(key, data, labels, transforms, joints, side_files)
            errors = check_collection(key, collection, self._dataset["sensors"])
            if errors:
                raise DatasetError("\n".join(errors))
            taken = self._referenced_files()
            for name in files:
                check_side_file_name(name)
                if name in taken:
                    raise DatasetError(f"collection '{key}': side file '{name}' already belongs to "
                                       "another collection")
            for sensor, entry in collection["data"].items():
                name = entry.get("data_file")
                if name and name not in files and not os.path.isfile(os.path.join(self.folder, name)):
                    raise DatasetError(f"collection '{key}': data.{sensor}.data_file '{name}' is "
                                       "neither in side_files nor in the dataset folder")
            written = []
            try:
                for name, value in files.items():
                    written.append(os.path.join(self.folder, name))
                    self._write_side_file(key, name, value)
                self._dataset["collections"][key] = collection
                self.save()
            except BaseException:
                self._dataset["collections"].pop(key, None)
                for path in written:
                    _remove(path)
                raise
            self._next += 1
            return key

    def _write_side_file(self, key, name, value):
        lower = name.lower()
        if isinstance(value, np.ndarray) and lower.endswith((".png", ".tiff", ".tif")):
            write_image(self.folder, name, value)
        elif isinstance(value, dict) and lower.endswith(".pcd"):
            write_pcd(os.path.join(self.folder, name), value)
        else:
            raise DatasetError(f"collection '{key}': side file '{name}': expected an image array "
                               f"for .png/.tiff or a dict of arrays for .pcd, got {type(value).__name__}")

    def delete_collection(self, key):
        """Delete a collection (and its side files, after dataset.json no longer names them).

        Raises
        ------
        DatasetError
            ``collection '007' does not exist; existing: 000-006``.
        """
        with self.lock:
            collections = self._dataset["collections"]
            if isinstance(key, (int, np.integer)) and not isinstance(key, bool):
                key = ds.collection_key(key)
            if not isinstance(key, str) or key not in collections:
                raise DatasetError(f"collection {got(key) if not isinstance(key, str) else repr(key)} does not "
                                   f"exist; existing: {describe_keys(collections)}")
            # everything that can refuse comes before dataset.json is rewritten
            files = []
            for sensor, entry in (collections[key].get("data") or {}).items():
                name = entry.get("data_file") if isinstance(entry, dict) else None
                if name is not None:
                    try:
                        files.append(check_side_file_name(name))
                    except DatasetError as exc:
                        raise DatasetError(f"collection '{key}' not deleted: data.{sensor}.data_file: {exc}") from None
            removed = collections.pop(key)
            try:
                self.save()
            except BaseException:
                collections[key] = removed
                raise
            still_used = self._referenced_files()
            for name in files:
                if name not in still_used:
                    _remove(os.path.join(self.folder, name))
            return key


def _finite_scan(entry):
    """JSON has no NaN/inf: non-finite LaserScan ``ranges``/``intensities`` are stored as 0.0,
    which is below any ``range_min`` and so reads back as "no return" (the pre-REP-117 convention)."""
    if not isinstance(entry, dict) or not any(f in entry for f in ("ranges", "intensities")):
        return entry
    entry = dict(entry)
    for field in ("ranges", "intensities"):
        if field in entry:
            try:
                values = np.asarray(entry[field], dtype=float)
            except (TypeError, ValueError):
                continue  # left as is: dumps/check name the bad value
            entry[field] = np.where(np.isfinite(values), values, 0.0).tolist()
    return entry


def _remove(path):
    """Best-effort removal of a side file nothing references any more (an orphan is harmless)."""
    try:
        os.remove(path)
    except OSError:
        pass
