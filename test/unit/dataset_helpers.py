"""Shared data of the dataset tests (test_dataset.py, test_dataset_store.py): a three-sensor
dataset (rgb, lidar3d, lidar2d) with seeded images and clouds."""
import os

import numpy as np

from atom_rviz_calibration.dataset import collection_key, save_dataset, sensor_entry, write_image, write_pcd

INFO = {"height": 4, "width": 6, "distortion_model": "plumb_bob", "D": [0] * 5, "K": [1, 0, 3, 0, 1, 2, 0, 0, 1],
        "R": [1, 0, 0, 0, 1, 0, 0, 0, 1], "P": [1, 0, 3, 0, 0, 1, 2, 0, 0, 0, 1, 0]}
SENSORS = {
    "cam": sensor_entry("cam", "rgb", "cam_optical", "ee", "cam_link", "/cam/image_raw", [("world", "ee")], INFO),
    "lidar": sensor_entry("lidar", "lidar3d", "lidar", "world", "lidar_base", "/lidar/points", []),
    "scan": sensor_entry("scan", "lidar2d", "laser", "world", "laser_base", "/scan", []),
}
HEADER = {"stamp": {"secs": 10, "nsecs": 0}, "frame_id": "x"}


def image(seed=0):
    return np.random.default_rng(seed).integers(0, 256, (4, 6, 3), dtype=np.uint8)


def cloud(n=50, seed=0):
    rng = np.random.default_rng(seed)
    return {"x": rng.normal(size=n).astype(np.float32), "y": rng.normal(size=n).astype(np.float32),
            "z": rng.normal(size=n).astype(np.float32),
            "intensity": rng.uniform(0, 100, n).astype(np.float32),
            "ring": rng.integers(0, 16, n).astype(np.uint16)}


def collection_parts(key="{key}", n_idxs=5):
    data = {"cam": {"header": HEADER, "height": 4, "width": 6, "encoding": "bgr8",
                    "data_file": f"cam_{key}.png"},
            "lidar": {"header": HEADER, "height": 1, "width": 50,
                      "fields": ["x", "y", "z", "intensity", "ring"], "data_file": f"lidar_{key}.pcd"},
            "scan": {"header": HEADER, "angle_min": -1.0, "angle_max": 1.0, "angle_increment": 0.5,
                     "range_min": 0.1, "range_max": 30.0, "ranges": [1.0, 2.0, 3.0, 4.0, 5.0]}}
    labels = {"pattern_1": {
        "cam": {"detected": True, "idxs": [{"id": i, "x": 1.5 + i, "y": 2.25} for i in range(3)]},
        "lidar": {"detected": True, "idxs": list(range(n_idxs)), "idxs_limit_points": [0, 4]},
        "scan": {"detected": False, "idxs": [], "idxs_limit_points": []}}}
    transforms = {"world-ee": {"trans": [0.1, 0.2, 0.3], "quat": [0, 0, 0, 1], "parent": "world",
                               "child": "ee"}}
    return data, labels, transforms, {"shoulder": {"position": 0.3}}


def write_dataset(folder, n=3):
    """A dataset of n collections written with the plain functions (not the store)."""
    dataset = {"_metadata": {"version": "3.0"}, "calibration_config": {}, "sensors": SENSORS,
               "collections": {}, "patterns": {}}
    for i in range(n):
        key = collection_key(i)
        data, labels, transforms, joints = collection_parts(key)
        write_image(str(folder), f"cam_{key}.png", image(i))
        write_pcd(os.path.join(folder, f"lidar_{key}.pcd"), cloud(seed=i))
        dataset["collections"][key] = {"data": data, "labels": labels, "transforms": transforms,
                                       "joints": joints}
    save_dataset(dataset, str(folder))
    return dataset


def add(store, n_idxs=5, seed=0):
    data, labels, transforms, joints = collection_parts(n_idxs=n_idxs)
    return store.add_collection(data, labels, transforms, joints,
                                side_files={"cam_{key}.png": image(seed), "lidar_{key}.pcd": cloud(seed=seed)})
