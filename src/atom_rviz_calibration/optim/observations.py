"""Turn one collection's labels into measurement arrays (corners in px, LiDAR points in m).

Pure numpy; the side-file loader is injected (``load_data(collection_key, sensor_name)``), so
tests can feed synthetic points without files.
"""
import numpy as np

from ..errors import DatasetError


def camera_corners(label, pattern, where):
    """Corner ids and pixels of an rgb label.

    Returns
    -------
    ids : ndarray of int, shape (n,)
    uv : ndarray, shape (n, 2), pixels
    """
    idxs = label.get("idxs") or []
    try:
        ids = np.array([int(p["id"]) for p in idxs], dtype=int)
        uv = np.array([[float(p["x"]), float(p["y"])] for p in idxs], dtype=float).reshape(-1, 2)
    except (KeyError, TypeError, ValueError) as exc:
        raise DatasetError(f"{where}: idxs must be a list of {{id, x, y}} ({exc})") from exc
    if not np.all(np.isfinite(uv)):
        bad = ids[~np.all(np.isfinite(uv), axis=1)].tolist()
        raise DatasetError(f"{where}: corner pixels are NaN/inf for ids {bad}")
    if len(ids) and (ids.min() < 0 or ids.max() >= pattern.n_corners):
        raise DatasetError(f"{where}: corner id out of range 0..{pattern.n_corners - 1}")
    if len(set(ids.tolist())) != len(ids):
        raise DatasetError(f"{where}: duplicate corner ids")
    return ids, uv


def _indices(label, key, n, where):
    try:
        idx = np.array([int(i) for i in (label.get(key) or [])], dtype=int)
    except (TypeError, ValueError) as exc:
        raise DatasetError(f"{where}: {key} must be a list of integer indices ({exc})") from exc
    if len(idx) and (idx.min() < 0 or idx.max() >= n):
        raise DatasetError(f"{where}: {key} has indices outside 0..{n - 1}")
    return idx


def scan_points(data, where):
    """All beams of an inline LaserScan as points in the scan frame, shape (n, 3), metres (NaN if invalid)."""
    try:
        ranges = np.array([np.nan if r is None else float(r) for r in data["ranges"]], dtype=float)
        a0, inc = float(data["angle_min"]), float(data["angle_increment"])
    except (KeyError, TypeError, ValueError) as exc:
        raise DatasetError(f"{where}: LaserScan needs ranges, angle_min, angle_increment ({exc})") from exc
    ang = a0 + inc * np.arange(len(ranges))
    return np.column_stack([ranges * np.cos(ang), ranges * np.sin(ang), np.zeros(len(ranges))])


def _cloud_xyz(raw, where):
    """(n, 3) from whatever the dataset returns for a cloud (array, structured array, dict; see dataset.load_sensor_data)."""
    if isinstance(raw, dict):
        for key in ("points", "xyz"):
            if key in raw:
                return _cloud_xyz(raw[key], where)
        if all(k in raw for k in "xyz"):
            return np.column_stack([np.asarray(raw[k], dtype=float) for k in "xyz"])
    arr = np.asarray(raw)
    if arr.dtype.names and all(k in arr.dtype.names for k in "xyz"):
        return np.column_stack([arr[k].astype(float).ravel() for k in "xyz"])
    arr = np.asarray(raw, dtype=float)
    if arr.ndim == 2 and arr.shape[1] >= 3:
        return arr[:, :3]
    raise DatasetError(f"{where}: point cloud data has an unexpected shape {arr.shape}")


def depth_points(raw, camera_info, where):
    """Back-project a depth image (uint16 mm or float m) to (h*w, 3) points, metres (NaN = no depth)."""
    img = np.asarray(raw)
    if img.ndim != 2:
        raise DatasetError(f"{where}: depth image must be 2-D, got shape {img.shape}")
    z = img.astype(float) / 1000.0 if img.dtype.kind in "ui" else img.astype(float)
    z[z <= 0] = np.nan
    K = np.asarray(camera_info["K"], dtype=float).reshape(3, 3)
    v, u = np.indices(img.shape)
    x = (u - K[0, 2]) / K[0, 0] * z
    y = (v - K[1, 2]) / K[1, 1] * z
    return np.column_stack([x.ravel(), y.ravel(), z.ravel()])


def lidar_points(modality, label, data, load_data, ckey, sname, camera_info, where):
    """Board and limit points of a LiDAR / depth label in the sensor frame.

    Returns
    -------
    board : ndarray, shape (n, 3), metres
    limit : ndarray, shape (m, 3), metres
    """
    if modality == "lidar2d":
        pts = scan_points(data, where)
    else:
        try:
            raw = load_data(ckey, sname)
        except DatasetError:
            raise
        except (OSError, ValueError, KeyError) as exc:
            raise DatasetError(f"{where}: cannot read the sensor's data file "
                               f"'{data.get('data_file')}': {exc}") from exc
        pts = depth_points(raw, camera_info, where) if modality == "depth" else _cloud_xyz(raw, where)
    board = pts[_indices(label, "idxs", len(pts), where)]
    limit = pts[_indices(label, "idxs_limit_points", len(pts), where)]
    for what, p in (("idxs", board), ("idxs_limit_points", limit)):
        if not np.all(np.isfinite(p)):
            raise DatasetError(f"{where}: labelled points ({what}) include NaN/inf measurements")
    return board, limit
