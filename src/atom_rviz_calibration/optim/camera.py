"""Camera projection with analytic Jacobians (OpenCV's), for the three supported models.

Intrinsics vectors are ``[fx, fy, cx, cy, d...]`` with the distortion in OpenCV order:
``plumb_bob`` (k1 k2 p1 p2 k3, 5), ``rational_polynomial`` (k1 k2 p1 p2 k3 k4 k5 k6, 8),
``equidistant`` (k1 k2 k3 k4, 4). Pure numpy/OpenCV; never imports rospy.
"""
import cv2
import numpy as np

N_DIST = {"plumb_bob": 5, "rational_polynomial": 8, "equidistant": 4}


class CameraModelError(ValueError):
    """Unknown distortion model or malformed camera_info."""


def intrinsics_from_camera_info(info, where="camera_info"):
    """``(model, vector)`` from a sensor_msgs/CameraInfo-like dict (keys K, D, distortion_model).

    Returns
    -------
    model : str
    vector : ndarray, shape (4 + n_dist,)
        ``[fx, fy, cx, cy, d...]``; D is zero-padded / truncated to the model's length.
    """
    model = (info.get("distortion_model") or "plumb_bob").strip()
    if model not in N_DIST:
        raise CameraModelError(f"{where}: distortion_model '{model}' is not supported "
                               f"(expected one of {sorted(N_DIST)})")
    try:
        K = np.asarray(info["K"], dtype=float).reshape(3, 3)
    except (KeyError, ValueError) as exc:
        raise CameraModelError(f"{where}: K must be 9 numbers, got {info.get('K')!r}") from exc
    D = np.zeros(N_DIST[model])
    d = np.asarray(info.get("D") or [], dtype=float).ravel()[:N_DIST[model]]
    D[:len(d)] = d
    vec = np.concatenate([[K[0, 0], K[1, 1], K[0, 2], K[1, 2]], D])
    if not np.all(np.isfinite(vec)) or vec[0] <= 0 or vec[1] <= 0:
        raise CameraModelError(f"{where}: intrinsics must be finite with fx, fy > 0, got {vec.tolist()}")
    return model, vec


def camera_matrix(vec):
    """(3, 3) K from an intrinsics vector."""
    fx, fy, cx, cy = vec[:4]
    return np.array([[fx, 0.0, cx], [0.0, fy, cy], [0.0, 0.0, 1.0]])


def project(points, model, vec, jacobian=False):
    """Project camera-frame points into the image.

    Parameters
    ----------
    points : ndarray, shape (n, 3), metres, camera optical frame (z forward)
    model : str
    vec : ndarray, intrinsics vector (see module doc)
    jacobian : bool

    Returns
    -------
    uv : ndarray, shape (n, 2), pixels
    d_uv_d_point : ndarray, shape (n, 2, 3)  (only with ``jacobian``)
    d_uv_d_intrinsics : ndarray, shape (n, 2, len(vec))  (only with ``jacobian``)
    """
    pts = np.ascontiguousarray(points, dtype=float).reshape(-1, 1, 3)
    n = pts.shape[0]
    K, D = camera_matrix(vec), np.asarray(vec[4:], dtype=float)
    if n == 0:
        z = np.zeros((0, 2))
        return (z, np.zeros((0, 2, 3)), np.zeros((0, 2, len(vec)))) if jacobian else z
    zero = np.zeros(3)
    if model == "equidistant":
        uv, J = cv2.fisheye.projectPoints(pts, zero, zero, K, D)
        uv = uv.reshape(n, 2)
        if not jacobian:
            return uv
        J = J.reshape(n, 2, -1)  # columns: f(2) c(2) k(4) om(3) T(3) alpha(1)
        return uv, J[:, :, 11:14], J[:, :, 0:8]
    uv, J = cv2.projectPoints(pts, zero, zero, K, D)
    uv = uv.reshape(n, 2)
    if not jacobian:
        return uv
    J = J.reshape(n, 2, -1)  # columns: rvec(3) tvec(3) f(2) c(2) dist(n)
    return uv, J[:, :, 3:6], J[:, :, 6:6 + len(vec)]


def apply_to_camera_info(info, model, vec):
    """Return a copy of a camera_info dict with K, D and P's intrinsic part replaced by ``vec``."""
    out = dict(info)
    K = camera_matrix(vec)
    out["K"] = K.ravel().tolist()
    out["D"] = [float(v) for v in vec[4:]]
    out["distortion_model"] = model
    P = np.asarray(info.get("P") or np.hstack([K, np.zeros((3, 1))]).ravel(), dtype=float).reshape(3, 4).copy()
    P[:3, :3] = K
    out["P"] = P.ravel().tolist()
    return out
