"""LiDAR ray casting against the demo scene: the board, the floor, the room and clutter boxes.

Vectorised numpy, no per-ray loops. A scene is a :class:`Scene` (room box + axis-aligned clutter
boxes, all in ``world``); the board is a rectangle ``pattern.extent`` in the pattern's z = 0 plane,
posed by ``T_world_pattern``. Rays that hit nothing are dropped (3D) or reported as ``inf`` (2D,
REP 117). Pure Python; never imports rospy.
"""
import numpy as np

from ..geometry import invert
from .robot import LIDAR2D, LIDAR3D

#: hit ids
NONE, BOARD, FLOOR, ROOM = -1, 0, 1, 2
_INTENSITY = {BOARD: 100.0, FLOOR: 15.0, ROOM: 35.0}


class Scene:
    """Static world geometry around the demo robot.

    Parameters
    ----------
    room : tuple of 6 floats
        ``(xmin, xmax, ymin, ymax, zmin, zmax)`` of the room's inside, metres (floor at z = 0).
    boxes : ndarray, shape (m, 6)
        Clutter boxes ``(xmin, xmax, ymin, ymax, zmin, zmax)``, metres, axis-aligned in ``world``.
    """

    def __init__(self, room=(-2.5, 4.5, -3.0, 3.5, 0.0, 3.0), boxes=None):
        self.room = np.asarray(room, dtype=float)
        self.boxes = np.zeros((0, 6)) if boxes is None else np.asarray(boxes, dtype=float).reshape(-1, 6)


def default_scene(seed=0):
    """The demo room with seeded clutter boxes kept clear of the board's working volume."""
    rng = np.random.default_rng([seed, 31])
    boxes = []
    # places along the walls and behind the board; never in x 0.9..2.6, |y| < 1.1 (board area)
    anchors = [(3.4, -1.5), (3.6, 0.2), (3.3, 1.8), (-1.6, -2.0), (-1.8, 1.5), (1.5, -2.4), (1.0, 2.6), (2.6, 2.5)]
    for ax, ay in anchors:
        sx, sy, sz = rng.uniform(0.3, 0.9), rng.uniform(0.3, 0.9), rng.uniform(0.3, 1.6)
        cx, cy = ax + rng.uniform(-0.2, 0.2), ay + rng.uniform(-0.2, 0.2)
        boxes.append((cx - sx / 2, cx + sx / 2, cy - sy / 2, cy + sy / 2, 0.0, sz))
    return Scene(boxes=np.array(boxes))


def cast_rays(origin, dirs, scene, T_world_pattern, pattern, with_board=True):
    """Distance to the first hit along each ray.

    Parameters
    ----------
    origin : ndarray, shape (3,)
        Ray origin in ``world``, metres.
    dirs : ndarray, shape (n, 3)
        Unit directions in ``world``.
    scene : Scene or None
        None: the board only.
    T_world_pattern : ndarray, shape (4, 4)
    pattern : atom_rviz_calibration.geometry.patterns.Pattern

    Returns
    -------
    t : ndarray, shape (n,)
        Range, metres (``inf`` where nothing is hit).
    hit : ndarray of int, shape (n,)
        ``BOARD``, ``FLOOR``, ``ROOM``, ``3 + k`` for clutter box ``k``, or ``NONE``.
    """
    o = np.asarray(origin, dtype=float)
    d = np.asarray(dirs, dtype=float)
    n = len(d)
    t = np.full(n, np.inf)
    hit = np.full(n, NONE)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        if scene is not None:
            _cast_scene(o, d, scene, t, hit)
        if with_board:
            T_p_w = invert(T_world_pattern)
            op = T_p_w[:3, :3] @ o + T_p_w[:3, 3]
            dp = d @ T_p_w[:3, :3].T
            tp = -op[2] / dp[:, 2]
            xy = op[:2] + tp[:, None] * dp[:, :2]
            on = np.isfinite(tp) & (tp > 0) & pattern.contains(xy) & (tp < t)
            t[on] = tp[on]
            hit[on] = BOARD
    return t, hit


def _cast_scene(o, d, scene, t, hit):
    """Room (inside box; its floor tagged FLOOR) and clutter boxes (slab test), in place."""
    n = len(d)
    best_axis = np.zeros(n, dtype=int)
    for axis in range(3):  # room: the nearest wall the ray leaves through
        lo, hi = scene.room[2 * axis], scene.room[2 * axis + 1]
        di = d[:, axis]
        ta = np.where(di > 0, (hi - o[axis]) / di, np.where(di < 0, (lo - o[axis]) / di, np.inf))
        closer = (ta > 0) & (ta < t)
        t[closer] = ta[closer]
        best_axis[closer] = axis
    ok = np.isfinite(t)
    hit[ok] = np.where((best_axis[ok] == 2) & (d[ok, 2] < 0), FLOOR, ROOM)
    for k, box in enumerate(scene.boxes):  # a loop over boxes, vectorised over rays
        tmin = np.zeros(n)
        tmax = t.copy()
        for axis in range(3):
            lo, hi = box[2 * axis], box[2 * axis + 1]
            di = d[:, axis]
            t1, t2 = (lo - o[axis]) / di, (hi - o[axis]) / di
            parallel = di == 0
            inside = (o[axis] >= lo) & (o[axis] <= hi)
            near = np.where(parallel, -np.inf if inside else np.inf, np.minimum(t1, t2))
            far = np.where(parallel, np.inf if inside else -np.inf, np.maximum(t1, t2))
            tmin = np.maximum(tmin, near)
            tmax = np.minimum(tmax, far)
        closer = (tmin <= tmax) & (tmin > 0) & (tmin < t)
        t[closer] = tmin[closer]
        hit[closer] = 3 + k


def lidar3d_directions():
    """Unit ray directions in the ``lidar3d`` frame, shape (n, 3), and ring ids, shape (n,).

    Azimuth-major order (as a VLP-16 driver emits): all 16 rings at one azimuth, then the next.
    """
    el = LIDAR3D["elevations"]
    az = np.arange(0.0, 2 * np.pi, LIDAR3D["azimuth_step"])
    A, E = np.meshgrid(az, el, indexing="ij")
    dirs = np.stack([np.cos(E) * np.cos(A), np.cos(E) * np.sin(A), np.sin(E)], axis=-1).reshape(-1, 3)
    rings = np.tile(np.arange(len(el), dtype=np.uint16), len(az))
    return dirs, rings


_DIRS3D = lidar3d_directions()


def lidar2d_angles():
    """Beam angles (rad) of the 2D LiDAR, shape (n,)."""
    n = int(round((LIDAR2D["angle_max"] - LIDAR2D["angle_min"]) / LIDAR2D["angle_increment"])) + 1
    return LIDAR2D["angle_min"] + np.arange(n) * LIDAR2D["angle_increment"]


def scan3d(T_world_lidar, scene, T_world_pattern, pattern, range_noise=0.01, rng=None, with_board=True,
           board_only=False):
    """A simulated 3D LiDAR sweep.

    Parameters
    ----------
    T_world_lidar : ndarray, shape (4, 4)
        True pose of the ``lidar3d`` data frame.
    range_noise : float
        Gaussian range noise sigma, metres (along each ray).
    rng : numpy.random.Generator, optional
        Noise source (no noise when None).
    board_only : bool
        Keep only the board's points (the ``--labels perfect`` fast path).

    Returns
    -------
    dict
        ``points`` (n, 3) float32 in the lidar frame, metres; ``intensity`` (n,) float32;
        ``ring`` (n,) uint16; ``on_board`` (n,) bool (the ray caster's truth).
    """
    dirs, rings = _DIRS3D
    R = T_world_lidar[:3, :3]
    t, hit = cast_rays(T_world_lidar[:3, 3], dirs @ R.T, None if board_only else scene, T_world_pattern,
                       pattern, with_board)
    keep = np.isfinite(t) & (t >= LIDAR3D["range_min"]) & (t <= LIDAR3D["range_max"])
    if board_only:
        keep &= hit == BOARD
    t, hit, dirs, rings = t[keep], hit[keep], dirs[keep], rings[keep]
    if rng is not None and range_noise > 0:
        t = t + rng.normal(0.0, range_noise, size=t.shape)
    intensity = np.full(len(t), 60.0)  # clutter
    for h, value in _INTENSITY.items():
        intensity[hit == h] = value
    return {"points": (dirs * t[:, None]).astype(np.float32), "intensity": intensity.astype(np.float32),
            "ring": rings.astype(np.uint16), "on_board": hit == BOARD}


def scan2d(T_world_lidar, scene, T_world_pattern, pattern, range_noise=0.01, rng=None, with_board=True):
    """A simulated LaserScan: ranges (n,) metres (``inf`` = no return) and the on-board truth (n,) bool."""
    ang = lidar2d_angles()
    dirs = np.column_stack([np.cos(ang), np.sin(ang), np.zeros_like(ang)])
    t, hit = cast_rays(T_world_lidar[:3, 3], dirs @ T_world_lidar[:3, :3].T, scene, T_world_pattern,
                       pattern, with_board)
    if rng is not None and range_noise > 0:
        t = t + rng.normal(0.0, range_noise, size=t.shape)
    bad = ~np.isfinite(t) | (t < LIDAR2D["range_min"]) | (t > LIDAR2D["range_max"])
    t[bad] = np.inf
    return {"ranges": t.astype(np.float32), "on_board": (hit == BOARD) & ~bad}
