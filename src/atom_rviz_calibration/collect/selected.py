"""What one saved collection holds, ready to show: camera images with their corners (and, with a
calibration's results, the reprojected corners and the LiDAR points), LiDAR clouds with their labels
(and residuals), the pattern's pose and the sensors' frames.

collect_data's ``show_collection`` publishes what :func:`view_collection` returns. Pure Python
(numpy + OpenCV); never imports rospy. Frames: ``T_a_b`` (4, 4) maps points of frame b into a;
metres, pixels.
"""
import copy

import cv2
import numpy as np

from ..config import IMAGE_MODALITIES
from ..errors import AtomError, DatasetError
from ..geometry import Pattern, invert, matrix_from_trans_quat, transform_points
from ..optim import camera as cam
from ..optim.evaluation import sensor_pose
from ..optim.initial import pnp
from ..optim.observations import _cloud_xyz, camera_corners, scan_points
from .labelling.drawing import _text, draw_detection

MAGENTA, CYAN = (255, 0, 255), (255, 255, 0)
#: Point labels of a shown cloud.
OTHER, BOARD, LIMIT = 0, 1, 2


def _label(dataset, key, pname, sensor):
    return ((dataset["collections"][key].get("labels") or {}).get(pname) or {}).get(sensor) or {}


def calibrated_dataset(dataset, results, keys=None):
    """A copy of ``dataset`` whose atomic transforms are the results' ones.

    ``results`` is calibrate's ``-rf`` JSON: ``sensors.<s>.transform`` {parent, child, trans, quat}.
    Sensors without a transform in the results keep theirs. ``keys``: only these collections are
    in the copy (default: all).
    """
    out = copy.copy(dataset)
    out["collections"] = {k: copy.deepcopy(c) for k, c in dataset["collections"].items() if keys is None or k in keys}
    for s, r in ((results or {}).get("sensors") or {}).items():
        tf = (r or {}).get("transform") or {}
        sd = dataset["sensors"].get(s)
        if not sd or not tf.get("trans") or not tf.get("quat"):
            continue
        key = f"{sd['calibration_parent']}-{sd['calibration_child']}"
        for c in out["collections"].values():
            if key in (c.get("transforms") or {}):
                c["transforms"][key] = {**c["transforms"][key], "trans": list(tf["trans"]), "quat": list(tf["quat"])}
    return out


def pattern_pose(dataset, key, pattern, pname):
    """``(T_world_pattern, camera)`` from the PnP of the camera that sees most corners; (None, None)."""
    best = None
    for s, sd in dataset["sensors"].items():
        lab = _label(dataset, key, pname, s)
        if sd.get("modality") != "rgb" or not lab.get("detected") or not sd.get("camera_info"):
            continue
        n = len(lab.get("idxs") or [])
        if best is None or n > best[0]:
            best = (n, s, lab)
    if best is None or best[0] < 4:
        return None, None
    _, s, lab = best
    ids, uv = camera_corners(lab, pattern, f"collections.{key}.labels.{pname}.{s}")
    model, vec = cam.intrinsics_from_camera_info(dataset["sensors"][s]["camera_info"], f"sensors.{s}.camera_info")
    T_c_p = pnp(pattern.corners[ids], uv, model, vec)
    if T_c_p is None:
        return None, None
    return sensor_pose(dataset, key, s) @ T_c_p, s


def sensor_points(dataset, load_data, key, sensor):
    """Every point of a LiDAR's saved data in its frame, (n, 3) m (NaN for beams without a return)."""
    modality = dataset["sensors"][sensor].get("modality")
    data = dataset["collections"][key]["data"][sensor]
    where = f"collections.{key}.data.{sensor}"
    if modality == "lidar2d":
        return scan_points(data, where)
    return _cloud_xyz(load_data(key, sensor), where)


def cloud_view(dataset, load_data, key, sensor, pname, T_world_pattern=None):
    """``{"points" (n, 3), "label" (n,) 0/1/2, "residual" (n,) or None}`` of one LiDAR.

    ``residual``: signed distance (m) of board and limit points to the pattern's plane placed at
    ``T_world_pattern``, NaN elsewhere; None without a pattern pose. Beams without a return are
    left out.
    """
    pts = sensor_points(dataset, load_data, key, sensor)
    lab = _label(dataset, key, pname, sensor)
    label = np.zeros(len(pts), dtype=np.float32)
    if lab.get("detected"):
        for field, value in (("idxs", BOARD), ("idxs_limit_points", LIMIT)):
            idx = np.asarray(lab.get(field) or [], dtype=int)
            idx = idx[(idx >= 0) & (idx < len(pts))]
            label[idx] = value
    residual = None
    if T_world_pattern is not None:
        T_p_s = invert(T_world_pattern) @ sensor_pose(dataset, key, sensor)
        residual = np.full(len(pts), np.nan, dtype=np.float32)
        on = label > 0
        if on.any():
            residual[on] = transform_points(T_p_s, pts[on])[:, 2]
    keep = np.all(np.isfinite(pts), axis=1)
    return {"points": pts[keep], "label": label[keep], "residual": None if residual is None else residual[keep]}


def project_into(dataset, key, camera, T_world_points, points):
    """Pixels (m, 2) and ranges (m,) of ``points`` (n, 3, in the frame ``T_world_points``) that lie in
    front of ``camera`` and inside its image."""
    sd = dataset["sensors"][camera]
    model, vec = cam.intrinsics_from_camera_info(sd["camera_info"], f"sensors.{camera}.camera_info")
    P = transform_points(invert(sensor_pose(dataset, key, camera)) @ T_world_points, points)
    front = P[:, 2] > 0.05
    if not front.any():
        return np.zeros((0, 2)), np.zeros(0)
    uv = cam.project(P[front], model, vec)
    w, h = int(sd["camera_info"].get("width", 0) or 0), int(sd["camera_info"].get("height", 0) or 0)
    inside = np.all(np.isfinite(uv), axis=1)
    if w and h:
        inside &= (uv[:, 0] >= 0) & (uv[:, 0] < w) & (uv[:, 1] >= 0) & (uv[:, 1] < h)
    return uv[inside], np.linalg.norm(P[front][inside], axis=1)


def draw_reprojection(img, detected_uv, ids, predicted_uv):
    """Predicted corners (magenta crosses) joined to the detected ones (lines), in place."""
    for (u, v), (pu, pv) in zip(detected_uv, predicted_uv):
        if not np.all(np.isfinite([pu, pv])):
            continue
        a, b = (int(round(u)), int(round(v))), (int(round(pu)), int(round(pv)))
        cv2.line(img, a, b, CYAN, 1, cv2.LINE_AA)
        cv2.drawMarker(img, b, MAGENTA, cv2.MARKER_CROSS, 8, 1, cv2.LINE_AA)
    return img


def draw_points(img, uv, ranges):
    """Points coloured by range (jet colour map, near red → far blue), in place."""
    if not len(uv):
        return img
    lo, hi = float(np.min(ranges)), float(np.max(ranges))
    level = np.uint8(255 - np.clip((ranges - lo) / max(hi - lo, 1e-6), 0, 1) * 255)
    colours = cv2.applyColorMap(level.reshape(-1, 1), cv2.COLORMAP_JET).reshape(-1, 3)
    h, w = img.shape[:2]
    u, v = uv[:, 0].astype(int), uv[:, 1].astype(int)
    order = np.argsort(-ranges)  # far first: near points are drawn over them
    for du in (0, 1):  # 2 x 2 px dots
        for dv in (0, 1):
            uu, vv = np.clip(u + du, 0, w - 1), np.clip(v + dv, 0, h - 1)
            img[vv[order], uu[order]] = colours[order]
    return img


def camera_view(dataset, load_data, key, camera, pattern, pname, T_world_pattern=None, lidars=()):
    """The saved image (bgr8) with its corners drawn; with a pattern pose also the reprojected
    corners and the LiDAR points (``lidars``: [(T_world_lidar, points (n, 3))])."""
    lab = _label(dataset, key, pname, camera)
    notes = []
    try:
        base = load_data(key, camera)
    except DatasetError as exc:  # no image saved (e.g. a dataset made without side files): draw on grey
        info = dataset["sensors"][camera].get("camera_info") or {}
        base = np.full((int(info.get("height") or 480), int(info.get("width") or 640), 3), 60, np.uint8)
        notes.append(f"no saved image ({exc})")
    base = np.ascontiguousarray(base[..., :3] if base.ndim == 3 else cv2.cvtColor(base, cv2.COLOR_GRAY2BGR)).copy()
    for T_wl, pts in lidars:  # under the corners
        uv, rng = project_into(dataset, key, camera, T_wl, pts)
        draw_points(base, uv, rng)
    img = draw_detection(base, lab, pattern, "" if lab.get("detected") else "not detected in this collection")
    if T_world_pattern is not None and lab.get("detected") and lab.get("idxs"):
        ids, uv = camera_corners(lab, pattern, f"collections.{key}.labels.{pname}.{camera}")
        T_c_p = invert(sensor_pose(dataset, key, camera)) @ T_world_pattern
        model, vec = cam.intrinsics_from_camera_info(dataset["sensors"][camera]["camera_info"], camera)
        pred = cam.project(transform_points(T_c_p, pattern.corners[ids]), model, vec)
        draw_reprojection(img, uv, ids, pred)
        err = np.sqrt(np.mean((pred - uv) ** 2))
        notes.insert(0, f"reprojection RMS {err:.2f} px (magenta: calibrated)")
    h, w = img.shape[:2]
    scale = max(0.3, w / 2000.0)
    _text(img, f"collection {key} - {camera}" + (f" - {notes[0]}" if notes else ""), (10, h - 12),
          1.2 * scale, (255, 255, 255), 1)
    return img


def frame_axes(T, length=0.15):
    """Axis segments of frame ``T`` (4, 4): [(start (3,), end (3,), axis 0/1/2)]."""
    o = T[:3, 3]
    return [(o, o + T[:3, k] * length, k) for k in range(3)]


def view_collection(dataset, load_data, key, results=None, pattern_name=None):
    """Everything to show of collection ``key``.

    Parameters
    ----------
    dataset : dict
        The dataset (calibration_config, sensors, collections).
    load_data : callable
        ``load_data(collection, sensor)``: one side file.
    key : str
        The collection.
    results : dict, optional
        calibrate's results JSON: adds reprojections, residuals and the calibrated frames.
    pattern_name : str, optional
        Default: the results' pattern, else the first.

    Returns
    -------
    dict
        ``images`` {camera: bgr (h, w, 3)}, ``clouds`` {lidar: cloud_view dict + ``frame``},
        ``pattern`` (Pattern), ``T_world_pattern`` (4, 4) or None, ``pose_from`` (camera or
        "calibration"), ``frames`` [{sensor, initial (4, 4) T_world_data, calibrated (4, 4) or None}],
        ``errors`` [str] (what could not be shown, e.g. a missing side file).
    """
    if key not in dataset.get("collections", {}):
        raise DatasetError(f"collection '{key}' does not exist; existing: {', '.join(sorted(dataset.get('collections', {}))) or 'none'}")
    pats = dataset["calibration_config"]["calibration_patterns"]
    pname = pattern_name or next(iter(pats))
    pattern = Pattern(pats[pname], pname)
    shown = calibrated_dataset(dataset, results, [key]) if results else dataset
    col = dataset["collections"][key]
    T_wp, pose_from = pattern_pose(shown, key, pattern, pname)
    out = {"images": {}, "clouds": {}, "pattern": pattern, "pattern_name": pname, "T_world_pattern": T_wp,
           "pose_from": ("calibration" if results else pose_from), "frames": [], "errors": []}
    lidars = []
    for s, sd in dataset["sensors"].items():
        if s not in col.get("data", {}) or sd.get("modality") in IMAGE_MODALITIES:
            continue
        try:
            cv = cloud_view(shown, load_data, key, s, pname, T_wp if results else None)
            cv["frame"] = sd.get("link") or sd.get("calibration_child")
            out["clouds"][s] = cv
            lidars.append((sensor_pose(shown, key, s), cv["points"]))
        except (AtomError, OSError, ValueError) as exc:
            out["errors"].append(f"{s}: {exc}")
    for s, sd in dataset["sensors"].items():
        if s not in col.get("data", {}) or sd.get("modality") != "rgb":
            continue
        try:
            out["images"][s] = camera_view(shown, load_data, key, s, pattern, pname, T_wp if results else None,
                                           lidars if results and sd.get("camera_info") else ())
        except (AtomError, OSError, ValueError, cv2.error) as exc:
            out["errors"].append(f"{s}: {exc}")
    for s in dataset["sensors"]:
        try:
            initial = sensor_pose(dataset, key, s)
            calibrated = sensor_pose(shown, key, s) if results else None
        except AtomError:
            continue
        out["frames"].append({"sensor": s, "initial": initial, "calibrated": calibrated})
    return out


def results_transform(results, sensor):
    """The results' atomic transform (4, 4) of ``sensor`` or None."""
    tf = (((results or {}).get("sensors") or {}).get(sensor) or {}).get("transform") or {}
    if not tf.get("trans") or not tf.get("quat"):
        return None
    return matrix_from_trans_quat(np.asarray(tf["trans"], float), np.asarray(tf["quat"], float))
