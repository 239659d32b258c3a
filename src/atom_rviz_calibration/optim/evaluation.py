"""Evaluate a calibrated dataset: error vs ground truth, camera-to-camera and LiDAR-to-camera
reprojection on (held-out) collections. Pure numpy / OpenCV; never imports rospy.

- camera -> camera (px): the pattern pose is estimated from camera A's detected corners
  (solvePnP), carried into camera B through the calibrated transforms, and its corners projected
  into B and compared with B's detections of the same ids.
- LiDAR -> camera and depth -> camera (px): the LiDAR's (depth camera's) limit (border) points
  are carried into the camera and projected; each is compared with the projection of the nearest
  point of the board outline, the outline placed by the camera's own PnP pose of the pattern.
"""
import numpy as np

from ..config import MODALITIES
from ..errors import DatasetError
from ..geometry import Pattern, invert, transform_error, transform_points
from . import camera as cam
from .frames import chain_product
from .initial import pnp
from .observations import camera_corners, lidar_points

__all__ = ["sensor_pose", "atomic_transform", "truth_errors", "camera_to_camera", "lidar_to_camera",
           "evaluate_calibration"]


def _chain(sd):
    return [c["key"] if isinstance(c, dict) else str(c) for c in sd.get("chain") or []]


def sensor_pose(dataset, ckey, sensor):
    """T_world_data (4, 4) of ``sensor`` in collection ``ckey`` from the dataset's transforms."""
    tfs = dataset["collections"][ckey].get("transforms") or {}
    return chain_product(tfs, _chain(dataset["sensors"][sensor]), f"collections.{ckey}")


def atomic_transform(dataset, sensor):
    """The dataset's atomic transform (4, 4) of ``sensor`` (from its first collection)."""
    sd = dataset["sensors"][sensor]
    key = f"{sd['calibration_parent']}-{sd['calibration_child']}"
    first = sorted(dataset["collections"])[0]
    return chain_product(dataset["collections"][first]["transforms"], [key], f"collections.{first}")


def truth_errors(dataset, truth):
    """{sensor: (translation mm, rotation deg)} of the dataset's atomic transforms vs ``truth``."""
    out = {}
    for s in dataset["sensors"]:
        if s in truth:
            et, er = transform_error(atomic_transform(dataset, s), truth[s])
            out[s] = (et * 1e3, float(np.rad2deg(er)))
    return out


def _pattern(dataset, name=None):
    pats = dataset["calibration_config"]["calibration_patterns"]
    name = name or next(iter(pats))
    return name, Pattern(pats[name], name)


def _label(dataset, c, pname, s):
    lab = ((dataset["collections"][c].get("labels") or {}).get(pname) or {}).get(s) or {}
    return lab if lab.get("detected") and lab.get("idxs") else None


def _intr(dataset, s):
    return cam.intrinsics_from_camera_info(dataset["sensors"][s]["camera_info"], f"sensors.{s}.camera_info")


def camera_to_camera(dataset, ckeys, cam_a, cam_b, pattern_name=None, per_point=False):
    """RMS (px) of B's corners predicted from A's PnP pose; returns (rms, n_corners). Per
    coordinate, sqrt(mean(dx^2, dy^2)); with ``per_point`` per corner, sqrt(mean(dx^2 + dy^2))
    (OpenCV's reprojection error, sqrt(2) times the other)."""
    pname, pattern = _pattern(dataset, pattern_name)
    (ma, va), (mb, vb) = _intr(dataset, cam_a), _intr(dataset, cam_b)
    errs = []
    for c in ckeys:
        la, lb = _label(dataset, c, pname, cam_a), _label(dataset, c, pname, cam_b)
        if la is None or lb is None:
            continue
        ida, uva = camera_corners(la, pattern, f"collections.{c}.labels.{pname}.{cam_a}")
        idb, uvb = camera_corners(lb, pattern, f"collections.{c}.labels.{pname}.{cam_b}")
        T_a_p = pnp(pattern.corners[ida], uva, ma, va)
        common, ia, ib = np.intersect1d(ida, idb, return_indices=True)
        if T_a_p is None or not len(common):
            continue
        T_b_p = invert(sensor_pose(dataset, c, cam_b)) @ sensor_pose(dataset, c, cam_a) @ T_a_p
        uv = cam.project(transform_points(T_b_p, pattern.corners[common]), mb, vb)
        errs.append(uv - uvb[ib])
    if not errs:
        return None, 0
    e = np.vstack(errs)
    return float(np.sqrt(np.mean(np.sum(e * e, axis=1)) if per_point else np.mean(e * e))), len(e)


def _nearest_on_outline(pattern, xy):
    """Nearest point (n, 3) on the board's rectangular border to in-plane points xy (n, 2)."""
    x0, x1, y0, y1 = pattern.extent
    px, py = np.clip(xy[:, 0], x0, x1), np.clip(xy[:, 1], y0, y1)
    d = np.column_stack([np.abs(px - x0), np.abs(x1 - px), np.abs(py - y0), np.abs(y1 - py)])
    k = np.argmin(d, axis=1)
    px = np.where(k == 0, x0, np.where(k == 1, x1, px))
    py = np.where(k == 2, y0, np.where(k == 3, y1, py))
    return np.column_stack([px, py, np.zeros(len(px))])


def lidar_to_camera(dataset, ckeys, lidar, camera, load_data, pattern_name=None):
    """RMS (px, per point: image distance) between projected LiDAR limit points and the projected
    board outline; (rms, n)."""
    pname, pattern = _pattern(dataset, pattern_name)
    model, vec = _intr(dataset, camera)
    sd = dataset["sensors"][lidar]
    dists = []
    for c in ckeys:
        ll, lc = _label(dataset, c, pname, lidar), _label(dataset, c, pname, camera)
        if ll is None or lc is None:
            continue
        where = f"collections.{c}.labels.{pname}.{lidar}"
        _, limit = lidar_points(sd["modality"], ll, (dataset["collections"][c].get("data") or {}).get(lidar) or {},
                                load_data, c, lidar, sd.get("camera_info"), where)
        ids, uv = camera_corners(lc, pattern, f"collections.{c}.labels.{pname}.{camera}")
        T_c_p = pnp(pattern.corners[ids], uv, model, vec)
        if T_c_p is None or not len(limit):
            continue
        T_c_l = invert(sensor_pose(dataset, c, camera)) @ sensor_pose(dataset, c, lidar)
        pc = transform_points(T_c_l, limit)
        border = transform_points(T_c_p, _nearest_on_outline(pattern, transform_points(invert(T_c_p), pc)[:, :2]))
        front = (pc[:, 2] > 0.05) & (border[:, 2] > 0.05)
        if front.any():
            d = cam.project(pc[front], model, vec) - cam.project(border[front], model, vec)
            dists.append(np.linalg.norm(d, axis=1))
    if not dists:
        return None, 0
    d = np.concatenate(dists)
    return float(np.sqrt(np.mean(d * d))), len(d)


def evaluate_calibration(dataset, load_data, truth=None, test_collections=None, pattern_name=None):
    """All metrics, for the test collections (and the train collections, for reference).

    Returns
    -------
    dict
        ``{"truth": {sensor: {"translation_mm", "rotation_deg"}}, "test": [...], "train": [...],
        "pairs": [{"kind": "camera-camera"|"lidar-camera"|"depth-camera", "from", "to", "test_rms_px", "test_n",
        "train_rms_px", "train_n", "test_rms_point_px", "train_rms_point_px"}]}``: ``*_rms_px`` per
        coordinate for camera-camera pairs, ``*_rms_point_px`` per corner (OpenCV's convention);
        lidar-camera figures are image distances per point (both keys).
    """
    keys = sorted(dataset.get("collections") or {})
    if not keys:
        raise DatasetError("dataset: has no collections")
    test = list(test_collections) if test_collections else keys
    train = [k for k in keys if k not in set(test)]
    sensors = dataset.get("sensors") or {}
    cams = [s for s, d in sensors.items() if d.get("modality") == "rgb"]
    lidars = [s for s, d in sensors.items() if d.get("modality") in MODALITIES and d.get("modality") != "rgb"]
    pairs = []
    for kind, fn, A, Bs in (("camera-camera", camera_to_camera, cams, cams), ("lidar-camera", None, lidars, cams)):
        for a in A:
            for b in Bs:
                if a == b:
                    continue
                row = {"kind": "depth-camera" if sensors[a].get("modality") == "depth" else kind, "from": a, "to": b}
                for split, ks in (("test", test), ("train", train)):
                    rms, n = (camera_to_camera(dataset, ks, a, b, pattern_name) if fn else
                              lidar_to_camera(dataset, ks, a, b, load_data, pattern_name)) if ks else (None, 0)
                    row[f"{split}_rms_px"], row[f"{split}_n"] = rms, n
                    row[f"{split}_rms_point_px"] = (camera_to_camera(dataset, ks, a, b, pattern_name, per_point=True)[0]
                                                    if fn and ks else rms)
                pairs.append(row)
    out = {"test": test, "train": train, "pairs": pairs, "truth": None}
    if truth:
        out["truth"] = {s: {"translation_mm": t, "rotation_deg": r}
                        for s, (t, r) in truth_errors(dataset, truth).items()}
    return out
