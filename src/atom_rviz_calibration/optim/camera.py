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
    pts = np.ascontiguousarray(points, dtype=float).reshape(-1, 3)
    n = pts.shape[0]
    if n == 0:
        z = np.zeros((0, 2))
        return (z, np.zeros((0, 2, 3)), np.zeros((0, 2, len(vec)))) if jacobian else z
    if model != "equidistant":
        return _project_rational(pts, np.asarray(vec, dtype=float), jacobian)
    K, D, zero = camera_matrix(vec), np.asarray(vec[4:], dtype=float), np.zeros(3)
    uv, J = cv2.fisheye.projectPoints(pts.reshape(-1, 1, 3), zero, zero, K, D)
    uv = uv.reshape(n, 2)
    if not jacobian:
        return uv
    J = J.reshape(n, 2, -1)  # columns: f(2) c(2) k(4) om(3) T(3) alpha(1)
    return uv, J[:, :, 11:14], J[:, :, 0:8]


def _project_rational(P, vec, jacobian):
    """OpenCV's pinhole model (plumb_bob = rational with k4..k6 = 0), numpy, analytic Jacobians."""
    fx, fy, cx, cy = vec[:4]
    d = np.zeros(8)
    d[:len(vec) - 4] = vec[4:]
    k1, k2, p1, p2, k3, k4, k5, k6 = d
    iz = 1.0 / P[:, 2]
    x, y = P[:, 0] * iz, P[:, 1] * iz
    s = x * x + y * y
    a = 1 + s * (k1 + s * (k2 + s * k3))
    b = 1 + s * (k4 + s * (k5 + s * k6))
    rad = a / b
    xy = x * y
    xd = x * rad + 2 * p1 * xy + p2 * (s + 2 * x * x)
    yd = y * rad + p1 * (s + 2 * y * y) + 2 * p2 * xy
    uv = np.column_stack([fx * xd + cx, fy * yd + cy])
    if not jacobian:
        return uv
    da = k1 + s * (2 * k2 + 3 * k3 * s)
    db = k4 + s * (2 * k5 + 3 * k6 * s)
    drad = (da * b - a * db) / (b * b)               # d rad / d s
    dxx = rad + 2 * x * x * drad + 2 * p1 * y + 6 * p2 * x
    dxy = 2 * x * y * drad + 2 * p1 * x + 2 * p2 * y
    dyx = 2 * x * y * drad + 2 * p1 * x + 2 * p2 * y
    dyy = rad + 2 * y * y * drad + 6 * p1 * y + 2 * p2 * x
    n = len(P)
    Jp = np.empty((n, 2, 3))
    # d(x, y)/dP = iz * [[1, 0, -x], [0, 1, -y]]
    Jp[:, 0, 0], Jp[:, 0, 1] = fx * dxx * iz, fx * dxy * iz
    Jp[:, 0, 2] = -fx * (dxx * x + dxy * y) * iz
    Jp[:, 1, 0], Jp[:, 1, 1] = fy * dyx * iz, fy * dyy * iz
    Jp[:, 1, 2] = -fy * (dyx * x + dyy * y) * iz
    Jk = np.zeros((n, 2, len(vec)))
    Jk[:, 0, 0], Jk[:, 1, 1], Jk[:, 0, 2], Jk[:, 1, 3] = xd, yd, 1.0, 1.0
    s2, ib = s * s, 1.0 / b
    cols = [(x * s * ib, y * s * ib), (x * s2 * ib, y * s2 * ib), (2 * xy, s + 2 * y * y), (s + 2 * x * x, 2 * xy),
            (x * s2 * s * ib, y * s2 * s * ib)]
    rb = rad * ib  # d xd / d k4 = -x * a * s / b^2 = -x * rad * s / b
    cols += [(-x * rb * s, -y * rb * s), (-x * rb * s2, -y * rb * s2), (-x * rb * s2 * s, -y * rb * s2 * s)]
    for i, (cu, cv) in enumerate(cols[:len(vec) - 4]):
        Jk[:, 0, 4 + i], Jk[:, 1, 4 + i] = fx * cu, fy * cv
    return uv, Jp, Jk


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
