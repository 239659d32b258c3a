"""SE(3) helpers with explicit names. Pure numpy; never imports rospy.

Conventions
-----------
- A transform ``T_a_b`` (or ``b2a``) is a (4, 4) homogeneous matrix mapping points expressed in
  frame ``b`` into frame ``a``: ``p_a = T_a_b @ p_b``. ``concat(a2b_T, ...)`` multiplies left to
  right, so ``T_world_sensor = concat(T_world_base, T_base_sensor)``.
- Quaternions are ``[x, y, z, w]`` (ROS order), unit norm.
- Roll-pitch-yaw follow URDF: fixed axes X, then Y, then Z, i.e. ``R = Rz(yaw) @ Ry(pitch) @ Rx(roll)``.
- Rotation vectors are axis * angle, radians.
"""
import numpy as np

_EPS = 1e-12


def skew(v):
    """Cross-product matrix of ``v``, shape (3,) -> (3, 3)."""
    x, y, z = v
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def matrix_from_rotvec(rotvec):
    """Rotation matrix (3, 3) from a rotation vector (3,), radians (Rodrigues)."""
    rotvec = np.asarray(rotvec, dtype=float)
    theta = np.linalg.norm(rotvec)
    if theta < 1e-9:
        K = skew(rotvec)
        return np.eye(3) + K + 0.5 * K @ K
    k = rotvec / theta
    K = skew(k)
    return np.eye(3) + np.sin(theta) * K + (1.0 - np.cos(theta)) * (K @ K)


def rotvec_from_matrix(R):
    """Rotation vector (3,), radians, from a rotation matrix (3, 3). Stable near 0 and pi."""
    return rotvec_from_quat(quat_from_matrix(R))


def quat_from_matrix(R):
    """Unit quaternion ``[x, y, z, w]`` with w >= 0 from a rotation matrix (3, 3)."""
    R = np.asarray(R, dtype=float)[:3, :3]
    tr = np.trace(R)
    if tr > 0.0:
        s = 2.0 * np.sqrt(tr + 1.0)
        q = np.array([(R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s, 0.25 * s])
    elif R[0, 0] > R[1, 1] and R[0, 0] > R[2, 2]:
        s = 2.0 * np.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2])
        q = np.array([0.25 * s, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s, (R[2, 1] - R[1, 2]) / s])
    elif R[1, 1] > R[2, 2]:
        s = 2.0 * np.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2])
        q = np.array([(R[0, 1] + R[1, 0]) / s, 0.25 * s, (R[1, 2] + R[2, 1]) / s, (R[0, 2] - R[2, 0]) / s])
    else:
        s = 2.0 * np.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1])
        q = np.array([(R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, 0.25 * s, (R[1, 0] - R[0, 1]) / s])
    q /= np.linalg.norm(q)
    return -q if q[3] < 0 else q


def matrix_from_quat(quat):
    """Rotation matrix (3, 3) from a quaternion ``[x, y, z, w]`` (normalised here).

    Raises
    ------
    ValueError
        If the quaternion is not finite or has (near) zero norm.
    """
    q = np.asarray(quat, dtype=float)
    n = np.linalg.norm(q)
    if q.shape != (4,) or not np.all(np.isfinite(q)) or n < 1e-9:
        raise ValueError(f"invalid quaternion {list(np.ravel(quat))}: expected 4 finite values, non-zero norm")
    x, y, z, w = q / n
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def quat_from_rotvec(rotvec):
    """Quaternion ``[x, y, z, w]`` from a rotation vector (3,), radians."""
    rotvec = np.asarray(rotvec, dtype=float)
    theta = np.linalg.norm(rotvec)
    if theta < 1e-12:
        return np.array([0.5 * rotvec[0], 0.5 * rotvec[1], 0.5 * rotvec[2], 1.0]) / np.sqrt(1 + 0.25 * theta ** 2)
    axis = rotvec / theta
    return np.concatenate([axis * np.sin(theta / 2.0), [np.cos(theta / 2.0)]])


def rotvec_from_quat(quat):
    """Rotation vector (3,), radians, angle in [0, pi], from a quaternion ``[x, y, z, w]``."""
    q = np.asarray(quat, dtype=float)
    q = q / np.linalg.norm(q)
    if q[3] < 0:
        q = -q
    s = np.linalg.norm(q[:3])
    if s < 1e-12:
        return 2.0 * q[:3]
    angle = 2.0 * np.arctan2(s, q[3])
    return q[:3] / s * angle


def matrix_from_rpy(rpy):
    """Rotation matrix (3, 3) from URDF roll, pitch, yaw (radians): Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


def rpy_from_matrix(R):
    """URDF roll, pitch, yaw (radians) from a rotation matrix (3, 3); pitch in [-pi/2, pi/2]."""
    R = np.asarray(R, dtype=float)
    pitch = np.arctan2(-R[2, 0], np.hypot(R[0, 0], R[1, 0]))
    if np.hypot(R[0, 0], R[1, 0]) < 1e-9:  # gimbal lock: put everything in yaw
        return np.array([0.0, pitch, np.arctan2(-R[0, 1], R[1, 1])])
    return np.array([np.arctan2(R[2, 1], R[2, 2]), pitch, np.arctan2(R[1, 0], R[0, 0])])


def quat_from_rpy(rpy):
    """Quaternion ``[x, y, z, w]`` from URDF roll, pitch, yaw (radians)."""
    return quat_from_matrix(matrix_from_rpy(rpy))


def transform(R=None, t=None):
    """Homogeneous (4, 4) matrix from a rotation (3, 3) and a translation (3,), metres."""
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    if t is not None:
        T[:3, 3] = t
    return T


def matrix_from_trans_quat(trans, quat):
    """(4, 4) from a translation (3,) metres and a quaternion ``[x, y, z, w]``."""
    return transform(matrix_from_quat(quat), trans)


def trans_quat_from_matrix(T):
    """(translation (3,), quaternion ``[x, y, z, w]``) from a (4, 4) transform."""
    T = np.asarray(T, dtype=float)
    return T[:3, 3].copy(), quat_from_matrix(T[:3, :3])


def matrix_from_xyz_rpy(xyz, rpy):
    """(4, 4) from a URDF origin: ``xyz`` metres, ``rpy`` radians."""
    return transform(matrix_from_rpy(rpy), xyz)


def xyz_rpy_from_matrix(T):
    """URDF origin ``(xyz, rpy)`` from a (4, 4) transform."""
    T = np.asarray(T, dtype=float)
    return T[:3, 3].copy(), rpy_from_matrix(T[:3, :3])


def matrix_from_rotvec_trans(rotvec, trans):
    """(4, 4) from a rotation vector (3,) radians and a translation (3,) metres."""
    return transform(matrix_from_rotvec(rotvec), trans)


def rotvec_trans_from_matrix(T):
    """(rotation vector (3,), translation (3,)) from a (4, 4) transform."""
    T = np.asarray(T, dtype=float)
    return rotvec_from_matrix(T[:3, :3]), T[:3, 3].copy()


def invert(T):
    """Inverse of a rigid (4, 4) transform."""
    T = np.asarray(T, dtype=float)
    Ti = np.eye(4)
    Ti[:3, :3] = T[:3, :3].T
    Ti[:3, 3] = -T[:3, :3].T @ T[:3, 3]
    return Ti


def concat(*transforms):
    """Product of (4, 4) transforms, left to right: ``concat(a2b, b2c) = a2b @ b2c``."""
    out = np.eye(4)
    for T in transforms:
        out = out @ T
    return out


def transform_points(T, points):
    """Apply a (4, 4) transform to points, shape (n, 3) -> (n, 3)."""
    points = np.asarray(points, dtype=float)
    return points @ T[:3, :3].T + T[:3, 3]


def rotation_angle(R):
    """Angle (radians, in [0, pi]) of a rotation matrix (3, 3)."""
    c = (np.trace(np.asarray(R)[:3, :3]) - 1.0) / 2.0
    return float(np.arccos(np.clip(c, -1.0, 1.0)))


def transform_error(T_est, T_true):
    """Translation error (metres) and rotation error (radians) between two (4, 4) transforms.

    The error is that of ``inv(T_true) @ T_est``: distance between origins and the angle of the
    relative rotation.
    """
    D = invert(T_true) @ T_est
    return float(np.linalg.norm(D[:3, 3])), rotation_angle(D[:3, :3])


def perturb(T, translation, rotation, rng):
    """Move a (4, 4) transform by exactly ``translation`` metres and ``rotation`` radians.

    Directions are drawn from ``rng`` (a ``numpy.random.Generator``) uniformly on the sphere; the
    perturbation is applied in the transform's own (child) frame.
    """
    dt = rng.normal(size=3)
    dt *= translation / max(np.linalg.norm(dt), _EPS)
    axis = rng.normal(size=3)
    axis /= max(np.linalg.norm(axis), _EPS)
    return concat(T, transform(matrix_from_rotvec(axis * rotation), dt))
