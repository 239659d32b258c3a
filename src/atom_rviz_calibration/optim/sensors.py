"""One sensor's part of the calibration problem: its chain and its stacked measurements.

Rows are in view order (``ci`` = index into ``Problem.views``, one view = one collection x one
pattern). Cameras hold the pattern-frame corners ``X`` and their pixels ``uv``; LiDAR and depth
sensors hold their labelled points in the data frame (board points, then the limit points of
each view). Pure numpy.
"""
from dataclasses import dataclass

import numpy as np

from . import camera as cam
from ..errors import CalibrationError, DatasetError
from .frames import tf_matrix
from .moments import plane_moments
from .observations import camera_corners, lidar_points

DEFAULT_SIGMA = {"rgb": 0.5, "lidar3d": 0.01, "lidar2d": 0.01, "depth": 0.01}
UNITS = {"rgb": "px", "lidar3d": "m", "lidar2d": "m", "depth": "m"}


@dataclass
class Sensor:
    """One sensor: ``T_world_data(c) = chain.evaluate(state)[c]`` (the atomic transform ``A`` is one
    of the chain's factors unless the sensor is anchored)."""
    name: str
    modality: str
    sigma: float
    atomic_key: str
    A0: np.ndarray          # (4, 4) atomic transform read from the dataset
    chain: object           # chains.Chain, world -> data frame
    ci: np.ndarray          # (n,) view index of every measurement
    anchored: bool = False
    sigma_configured: float = None  # the noise sigma the options gave (``sigma`` may be re-estimated)
    sigma_limit: float = None       # LiDAR / depth: the limit points' own noise sigma (m), see residuals
    cal_parent: str = ""
    cal_child: str = ""
    model: str = ""         # camera only
    intrinsics: np.ndarray = None
    X: np.ndarray = None    # (n, 3) pattern-frame corners (rgb)
    uv: np.ndarray = None   # (n, 2) measured pixels (rgb)
    points: np.ndarray = None  # (n, 3) data-frame points (lidar/depth)
    is_limit: np.ndarray = None  # (n,) bool, limit (border) point
    limit_offset: np.ndarray = None  # (n,) m, expected inward offset of a limit point (0 elsewhere)
    limit_rows: np.ndarray = None  # indices of the limit points
    mom_ci: np.ndarray = None    # per-view plane-point moments in the data frame (see moments.py)
    mom_mean: np.ndarray = None
    mom: np.ndarray = None
    mom_n: np.ndarray = None
    ray: np.ndarray = None       # (n, 3) unit beam directions in the data frame
    w: np.ndarray = None         # (n,) plane rows' weights: base_w times the range weighting (1 elsewhere)
    noise_scale: np.ndarray = None  # (n,) a board point's noise in units of ``sigma`` (depth: grows with range)
    base_w: np.ndarray = None    # (n,) 1 / noise_scale^2
    depth_noise: str = "quadratic"  # depth sensors: "quadratic" (sigma grows with depth^2) or "constant"
    plane_rows: np.ndarray = None
    plane_h: np.ndarray = None   # (n_plane, 4) [p - mean; 1] per plane point

    @property
    def units(self):
        return UNITS[self.modality]

    @property
    def is_camera(self):
        return self.modality == "rgb"


def limit_offsets(board, limit):
    """Expected inward offset (m) of each limit point: half the beam spacing there.

    The last beam that hits the board lies, on average, half a beam step inside the true edge. The
    step is the angle to the angularly nearest other board point times the range (angles are not
    affected by range noise).
    """
    from scipy.spatial import cKDTree  # noqa: PLC0415
    if len(limit) == 0 or len(board) < 2:
        return np.zeros(len(limit))
    u = board / np.linalg.norm(board, axis=1, keepdims=True)
    ul = limit / np.linalg.norm(limit, axis=1, keepdims=True)
    d, _ = cKDTree(u).query(ul, k=2)
    chord = np.where(d[:, 0] < 1e-9, d[:, 1], d[:, 0])   # skip the point itself when it is a board point
    return 0.5 * 2 * np.arcsin(np.clip(chord / 2, 0, 1)) * np.linalg.norm(limit, axis=1)


def _sample(n, options, rng):
    r = float(options.sample_residuals or 1.0)
    if r >= 1.0:
        return np.arange(0, n, max(int(round(r)), 1))
    return np.sort(rng.choice(n, size=max(int(round(r * n)), 1), replace=False)) if n else np.arange(0)


def build_sensor(dataset, name, ckeys, views, use, patterns, chain, anchored, options, load_data, rng):
    """The :class:`Sensor` ``name``: its measurements in every view it saw (``use``: {(collection
    key, pattern name, sensor): label}); ``views`` (collection index, pattern index) pairs."""
    sd = dataset["sensors"][name]
    modality = sd.get("modality")
    atomic = f"{sd['calibration_parent']}-{sd['calibration_child']}"
    first = dataset["collections"][ckeys[0]].get("transforms") or {}
    if atomic not in first:
        raise DatasetError(f"collections.{ckeys[0]}.transforms: atomic transform '{atomic}' of sensor '{name}' is missing")
    A0 = tf_matrix(first[atomic], f"collections.{ckeys[0]}.transforms.{atomic}")
    X, uv, pts, lim, off, ci = [], [], [], [], [], []
    for v, (c_i, p_i) in enumerate(views):
        c, pat = ckeys[c_i], patterns[p_i]
        lab = use.get((c, pat.name, name))
        if lab is None:
            continue
        where = f"collections.{c}.labels.{pat.name}.{name}"
        if modality == "rgb":
            ids, px = camera_corners(lab, pat.pattern, where)
            X.append(pat.pattern.corners[ids])
            uv.append(px)
            ci.append(np.full(len(ids), v))
        else:
            col = dataset["collections"][c]
            board, limit = lidar_points(modality, lab, (col.get("data") or {}).get(name) or {}, load_data, c, name,
                                        sd.get("camera_info"), where)
            loff = limit_offsets(board, limit) if options.limit_bias_correction else np.zeros(len(limit))
            board = board[_sample(len(board), options, rng)]
            pts.append(np.vstack([board, limit]))
            lim.append(np.r_[np.zeros(len(board), bool), np.ones(len(limit), bool)])
            off.append(np.r_[np.zeros(len(board)), loff])
            ci.append(np.full(len(board) + len(limit), v))
    if not ci:
        names = ", ".join(p.name for p in patterns)
        raise DatasetError(f"sensor '{name}' has no detections of pattern{'s' if len(patterns) > 1 else ''} '{names}' "
                           f"in the selected collections ({', '.join(ckeys[:5])}{', ...' if len(ckeys) > 5 else ''}); "
                           "deselect it (-ssf)")
    sigma = float(options.sensor_sigma.get(name, options.sigma.get(modality, DEFAULT_SIGMA[modality])))
    if not sigma > 0:
        raise CalibrationError(f"noise sigma of sensor '{name}' must be > 0, got {sigma}")
    s = Sensor(name, modality, sigma, atomic, A0, chain, np.concatenate(ci), anchored=anchored,
               cal_parent=sd["calibration_parent"], cal_child=sd["calibration_child"], sigma_limit=sigma,
               depth_noise=options.depth_noise)
    if modality == "rgb":
        if not sd.get("camera_info"):
            raise DatasetError(f"sensors.{name}.camera_info: missing (needed to project corners)")
        s.model, s.intrinsics = cam.intrinsics_from_camera_info(sd["camera_info"], f"sensors.{name}.camera_info")
        s.X, s.uv = np.vstack(X), np.vstack(uv)
    else:
        s.points, s.is_limit, s.limit_offset = np.vstack(pts), np.concatenate(lim), np.concatenate(off)
        finish_lidar(s)
    s.sigma_configured = sigma
    return s


def finish_lidar(s):
    """Set a LiDAR / depth sensor's derived arrays (beams, plane moments, limit factors) from its
    ``points``, ``is_limit`` and ``ci``."""
    order = np.argsort(s.ci, kind="stable")  # already sorted; keep it guaranteed
    assert np.all(order == np.arange(len(order)))
    s.limit_rows = np.flatnonzero(s.is_limit)
    plane = ~s.is_limit
    s.noise_scale = np.ones(len(s.ci))
    if s.modality == "depth" and getattr(s, "depth_noise", "quadratic") == "quadratic":
        # a depth camera's depth noise grows with the square of the depth; along the pixel's ray
        # (what the range residual measures) it is 1 / cos(angle to the optical axis) larger:
        # sigma(point) = sigma * z * |p| / (1 m)^2, so ``sigma`` is the noise on the axis at 1 m
        z, rng_ = np.abs(s.points[:, 2]), np.linalg.norm(s.points, axis=1)
        s.noise_scale = np.where(plane, np.maximum(z * rng_, 1e-6), 1.0)
    s.base_w = 1.0 / s.noise_scale ** 2
    s.mom_ci, s.mom_mean, s.mom, s.mom_n = plane_moments(s.ci[plane], s.points[plane], s.base_w[plane])
    s.plane_rows = np.flatnonzero(plane)
    s.plane_h = np.column_stack([s.points[plane] - s.mom_mean[np.searchsorted(s.mom_ci, s.ci[plane])],
                                 np.ones(len(s.plane_rows))])
    s.ray = s.points / np.maximum(np.linalg.norm(s.points, axis=1), 1e-9)[:, None]
    s.w = s.base_w.copy()
    s.weighted = False
    s.segs = None
    # one detection's limit points count as two measurements (one per side): along an edge they
    # share the beam grid's quantisation error
    n_lim = np.bincount(s.ci[s.is_limit], minlength=int(s.ci.max(initial=-1)) + 1)
    s.limit_factor = np.where(s.is_limit, np.sqrt(np.maximum(n_lim[s.ci] / 2.0, 1.0)), 1.0)
