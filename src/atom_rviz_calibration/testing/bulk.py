"""Large demo-like datasets, fast: thousands of collections for the store's scale tests and benchmarks.

Each collection is one of a few demo collections (``demo.maker.collection`` with ``perfect`` labels of
the demo's two cameras, 3D LiDAR and 2D LiDAR: about 31 kB of dataset.json each, as collect_data writes them)
repeated under its own key, stamp and side file names. Side files are real but small (an 8 x 8 PNG
per camera; the LiDAR's board cloud as a binary PCD), written without fsync: this is test data.
Pure Python; never imports rospy.
"""
import json
import os

import numpy as np

from ..dataset import collection_key, write_image, write_pcd
from ..dataset.file import DATASET_FILE, DATASET_VERSION, dumps
from ..fileio import atomic_write_bytes

__all__ = ["bulk_dataset", "demo_parts"]

_KEY, _SECS = "@KEY@", 987654321  # placeholders in a template collection's JSON text
CAMERAS = ("hand_camera", "world_camera")
N_SENSORS = 4  # the demo's first four sensors (two cameras, the 3D and the 2D LiDAR): ~31 kB per collection


def demo_parts(templates=30, seed=0):
    """The demo's sections and ``templates`` collections to repeat.

    Returns
    -------
    dict
        ``sensors``, ``calibration_config``, ``patterns`` (the dataset sections), ``collections``
        (list of ``(data, labels, transforms, joints)``; camera and cloud entries name their side
        file ``<sensor>_{key}.<ext>``) and ``clouds`` (list of ``{field: ndarray (n,)}``, the 3D
        LiDAR's cloud of each).
    """
    from ..demo import maker
    from ..demo.config import demo_config
    from ..demo.scenario import scenario
    from ..demo.sim import SENSORS, DemoSim
    bulk_sensors = SENSORS[:N_SENSORS]
    sim = DemoSim(seed)
    cfg = demo_config()
    stops = scenario(templates, seed, sim.pattern)
    parts, clouds = [], []
    for i, stop in enumerate(stops):
        entry, cl = maker.collection(sim, i, stop, seed, labels="perfect", sensors=bulk_sensors)
        for s in CAMERAS:
            entry["data"][s]["data_file"] = f"{s}_{{key}}.png"
        entry["data"]["lidar3d"]["data_file"] = "lidar3d_{key}.pcd"
        fields = dict(cl["lidar3d"])
        fields.pop("file")
        parts.append((entry["data"], entry["labels"], entry["transforms"], entry["joints"]))
        clouds.append(fields)
    sensors = {s: e for s, e in maker._sensors_entry(sim, cfg).items() if s in bulk_sensors}
    return {"sensors": sensors, "calibration_config": cfg,
            "patterns": {"pattern_1": sim.pattern.to_json()}, "collections": parts, "clouds": clouds}


def _template(data, labels, transforms, joints):
    """JSON text of a collection with the key and the stamp's seconds as placeholders."""
    data = json.loads(json.dumps(data))
    for entry in data.values():
        if isinstance(entry.get("data_file"), str):
            entry["data_file"] = entry["data_file"].replace("{key}", _KEY)
        entry["header"]["stamp"]["secs"] = _SECS
    return dumps({"data": data, "labels": labels, "transforms": transforms, "joints": joints})


def bulk_dataset(folder, n, templates=30, seed=0, side_files=True):
    """Write ``folder/dataset.json`` with ``n`` demo-like collections ("000" ... ) and their side files.

    Parameters
    ----------
    folder : str
        Created if missing; an existing dataset.json is replaced.
    n : int
        Number of collections.
    templates, seed : int
        How many distinct demo collections are repeated, and their seed.
    side_files : bool
        Write the side files too (the kill tests check they exist).

    Returns
    -------
    dict
        ``path`` (dataset.json), ``bytes`` (its size) and ``parts`` (:func:`demo_parts`).
    """
    os.makedirs(folder, exist_ok=True)
    parts = demo_parts(templates, seed)
    texts = [_template(*c) for c in parts["collections"]]
    png, pcds = _side_bytes(folder, parts["clouds"]) if side_files else (None, None)
    chunks = []
    for i in range(n):
        key, t = collection_key(i), i % len(texts)
        chunks.append(f'"{key}": ' + texts[t].replace(_KEY, key).replace(str(_SECS), str(10 + 5 * i)))
        if side_files:
            for s in CAMERAS:
                _plain_write(os.path.join(folder, f"{s}_{key}.png"), png)
            _plain_write(os.path.join(folder, f"lidar3d_{key}.pcd"), pcds[t])
    meta = {"version": DATASET_VERSION, "date": "2026-01-01T00:00:00", "user": "bulk",
            "generator": "atom_rviz_calibration.testing.bulk", "collections_count": n}
    head = {"_metadata": meta, "calibration_config": parts["calibration_config"], "sensors": parts["sensors"]}
    text = dumps(head)[:-1] + ', "collections": {' + ", ".join(chunks) + '}, "patterns": ' + \
        dumps(parts["patterns"]) + "}"
    path = os.path.join(folder, DATASET_FILE)
    atomic_write_bytes(path, text.encode("utf-8"))
    return {"path": path, "bytes": len(text), "parts": parts}


def _side_bytes(folder, clouds):
    """The bytes of the small PNG and of each template's PCD (written once through the real writers)."""
    scratch = os.path.join(folder, ".bulk_scratch")
    os.makedirs(scratch, exist_ok=True)
    write_image(scratch, "i.png", np.random.default_rng(0).integers(0, 256, (8, 8, 3), dtype=np.uint8))
    png = _read(os.path.join(scratch, "i.png"))
    pcds = []
    for fields in clouds:
        write_pcd(os.path.join(scratch, "c.pcd"), fields)
        pcds.append(_read(os.path.join(scratch, "c.pcd")))
    for name in os.listdir(scratch):
        os.remove(os.path.join(scratch, name))
    os.rmdir(scratch)
    return png, pcds


def _read(path):
    with open(path, "rb") as f:
        return f.read()


def _plain_write(path, data):
    with open(path, "wb") as f:
        f.write(data)
