"""Initial state: atomic transforms from the dataset (optionally perturbed, ``-nig``), pattern
poses from the cameras' detections (solvePnP at the nominal sensor pose) or, when no camera sees
the pattern, from a LiDAR's board plane. Pure numpy / OpenCV."""
import cv2
import numpy as np

from ..geometry import invert, matrix_from_rotvec, perturb
from . import camera as cam
from .state import State


def pnp(X, uv, model, vec):
    """T_camera_pattern (4, 4) from >= 4 corners: X (n, 3) pattern frame, uv (n, 2) px; None if it fails."""
    if len(X) < 4:
        return None
    K, D = cam.camera_matrix(vec), np.asarray(vec[4:])
    pts = np.ascontiguousarray(uv, dtype=float).reshape(-1, 1, 2)
    if model == "equidistant":
        pts = cv2.fisheye.undistortPoints(pts, K, D, P=K)
        D = np.zeros(5)
    obj = np.ascontiguousarray(X, dtype=float).reshape(-1, 1, 3)
    try:
        ok, rvec, tvec = cv2.solvePnP(obj, pts, K, D, flags=cv2.SOLVEPNP_IPPE)
        if not ok:
            ok, rvec, tvec = cv2.solvePnP(obj, pts, K, D, flags=cv2.SOLVEPNP_ITERATIVE)
    except cv2.error:
        return None
    if not ok:
        return None
    T = np.eye(4)
    T[:3, :3] = matrix_from_rotvec(rvec.ravel())
    T[:3, 3] = tvec.ravel()
    return T


def plane_pose(points, pattern):
    """A rough T_sensor_pattern (4, 4) from board points (n, 3): z = board normal (away from the
    sensor), origin so that the board's centre sits at the points' centroid. In-plane rotation is
    a guess (x along the points' main direction); the limit points refine it."""
    c = points.mean(axis=0)
    _, _, vt = np.linalg.svd(points - c)
    z = vt[2] if vt[2] @ c > 0 else -vt[2]
    x = vt[0] - (vt[0] @ z) * z
    x /= np.linalg.norm(x)
    R = np.column_stack([x, np.cross(z, x), z])
    x0, x1, y0, y1 = pattern.extent
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = c - R @ np.array([(x0 + x1) / 2, (y0 + y1) / 2, 0.0])
    return T


def initial_atomic(problem, seed=None):
    """{sensor: A (4, 4)} and {additional transform: (4, 4)}: the dataset's, perturbed by
    ``options.noisy_initial_guess`` if set (every non-anchored sensor, then every additional
    transform, in order, so one's noise does not depend on the others)."""
    t, r = problem.options.noisy_initial_guess or (0.0, 0.0)
    rng = np.random.default_rng(seed)
    A = {}
    for s in problem.sensors:
        P = perturb(s.A0, float(t), float(r), rng)
        A[s.name] = s.A0.copy() if s.anchored or (t == 0 and r == 0) else P
    T = {}
    for name, tf in problem.tfs.items():
        P = perturb(tf.initial, float(t), float(r), rng)
        T[name] = tf.initial.copy() if (t == 0 and r == 0) else P
    return A, T


def _pattern_in_world(problem, s, Tws, K, v):
    """T_world_pattern in view ``v`` as seen by sensor ``s`` (``Tws`` its poses per collection), or None."""
    rows = s.ci == v
    if not rows.any():
        return None
    pattern = problem.patterns[int(problem.view_pattern[v])].pattern
    if s.is_camera:
        T = pnp(s.X[rows], s.uv[rows], s.model, K.get(s.name, s.intrinsics))
    else:
        board = s.points[rows & ~s.is_limit]
        T = plane_pose(board, pattern) if len(board) >= 3 else None
    return None if T is None else Tws[problem.view_collection[v]] @ T


def pattern_pose(problem, state, v, poses=None):
    """T_parent_pattern (4, 4) of view ``v`` from the best sensor that sees it (cameras first, most
    corners first) at ``state``'s sensor poses, or None. ``poses`` ({sensor: (C, 4, 4)}) saves
    evaluating the chains again."""
    poses = poses or {s.name: s.chain.evaluate(state, problem) for s in problem.sensors}
    order = sorted(problem.sensors, key=lambda s: (not s.is_camera, not s.anchored))
    cands = [(int(np.sum(s.ci == v)), s) for s in order if np.any(s.ci == v)]
    cams = [x for x in cands if x[1].is_camera]
    ranked = sorted(cams, key=lambda x: -x[0]) + [x for x in cands if not x[1].is_camera]
    k, c = int(problem.view_pattern[v]), int(problem.view_collection[v])
    for _, s in ranked:
        Twp = _pattern_in_world(problem, s, poses[s.name], state.K, v)
        if Twp is not None:
            return invert(problem.patterns[k].chain.evaluate(state, problem)[c]) @ Twp
    return None


def initial_state(problem, A=None):
    """State for the solver: atomic and additional transforms (default: :func:`initial_atomic`),
    intrinsics and joint parameters from the dataset, pattern poses from the best sensor of each
    view (:func:`pattern_pose`; a fixed pattern: its first view that has one; an anchored pattern:
    its recorded pose)."""
    A, T = (A, {n: tf.initial.copy() for n, tf in problem.tfs.items()}) if A is not None else \
        initial_atomic(problem, problem.options.seed)
    K = {s.name: s.intrinsics.copy() for s in problem.sensors if s.is_camera}
    J = {name: jm.initial.copy() for name, jm in problem.joints.items()}
    V = len(problem.views)
    state = State(A, np.tile(np.eye(4), (V, 1, 1)), K, T, J)
    poses = {s.name: s.chain.evaluate(state, problem) for s in problem.sensors}
    for k, p in enumerate(problem.patterns):
        views = np.flatnonzero(problem.view_pattern == k)
        if p.anchored:
            state.B[views] = p.recorded[problem.view_collection[views]]
            continue
        found = None
        for v in views:
            est = pattern_pose(problem, state, v, poses)
            if est is not None:
                state.B[v] = est
                found = est if found is None else found
                if p.fixed:
                    break
        if p.fixed and found is not None:
            state.B[views] = found
    return state
