"""Build the calibration problem from a dataset: sensors, collections, measurements, initial state.

A ``Problem`` holds, per sensor, the stacked measurements of every selected collection (rows in
collection order, ``ci`` = index into ``Problem.collections``) and the fixed parts of its TF chain:
``T_world_data(c) = P[c] @ A @ Q[c]`` with ``A`` the atomic transform being calibrated. The
pattern pose is ``T_world_pattern(c) = W[c] @ B[c]`` (``W`` = world -> pattern parent link; one
``B`` shared by all collections when the pattern is ``fixed``). Pure numpy; never imports rospy.
"""
from dataclasses import dataclass, field

import numpy as np

from ..geometry import Pattern
from . import camera as cam
from ..errors import CalibrationError, DatasetError, SelectionError
from .frames import chain_product, path_from_world, split_chain, tf_matrix
from .moments import plane_moments
from .observations import camera_corners, lidar_points

DEFAULT_SIGMA = {"rgb": 0.5, "lidar3d": 0.01, "lidar2d": 0.01, "depth": 0.01}
UNITS = {"rgb": "px", "lidar3d": "m", "lidar2d": "m", "depth": "m"}
# LiDAR board-point residuals: "range" (error along the beam, ML for range noise, per point),
# "plane" (point-to-plane distance, summed by moments: fastest), "plane_weighted" (/ cos, moments + IRLS)
LIDAR_RESIDUALS = ("range", "plane", "plane_weighted")


@dataclass
class Options:
    """What to calibrate and how (the calibrate flags, as plain values).

    Attributes
    ----------
    sigma : dict
        Measurement noise per modality (px for rgb, m otherwise); residuals are divided by it.
    sensor_sigma : dict
        Per-sensor override of ``sigma``.
    optimize_intrinsics : bool
        Add fx fy cx cy + distortion of every camera to the parameters (``-oi``).
    use_incomplete_collections, remove_partial_detections : bool
        ``-uic`` / ``-rpd``.
    sample_residuals : float
        ``-sr``: fraction (<= 1) of LiDAR points kept at random, or a stride (> 1).
    seed : int or None
        ``-ss``: seeds sampling and the noisy initial guess.
    noisy_initial_guess : (float, float)
        ``-nig``: metres and radians added to every non-anchored sensor's initial atomic transform.
    loss : {"linear", "huber", "soft_l1"}; f_scale : float (in sigmas)
    estimate_noise : bool
        Estimate every sensor's noise sigma from its residuals (starting from ``sigma``).
    reject_outliers : bool; outlier_threshold : float (robust sigmas)
        Drop gross collection x sensor detections and re-solve (see :mod:`.verdict`).
    """
    sigma: dict = field(default_factory=lambda: dict(DEFAULT_SIGMA))
    sensor_sigma: dict = field(default_factory=dict)
    optimize_intrinsics: bool = False
    use_incomplete_collections: bool = False
    remove_partial_detections: bool = False
    sample_residuals: float = 1.0
    seed: object = None
    noisy_initial_guess: tuple = (0.0, 0.0)
    loss: str = "linear"
    f_scale: float = 2.0
    limit_bias_correction: bool = True
    lidar_residual: str = "range"  # one of LIDAR_RESIDUALS
    min_cos_incidence: float = 0.25
    max_iterations: int = 100
    estimate_noise: bool = True
    reject_outliers: bool = True
    outlier_threshold: float = 10.0
    ftol: float = 1e-10
    xtol: float = 1e-10
    pattern: object = None
    collections: object = None
    sensors: object = None


@dataclass
class Sensor:
    """One sensor's part of the problem (see module doc for P, Q)."""
    name: str
    modality: str
    sigma: float
    atomic_key: str
    A0: np.ndarray          # (4, 4) atomic transform read from the dataset
    P: np.ndarray           # (C, 4, 4) world -> calibration_parent
    Q: np.ndarray           # (C, 4, 4) calibration_child -> data frame
    ci: np.ndarray          # (n,) collection index of every measurement
    anchored: bool = False
    sigma_configured: float = None  # the noise sigma the options gave (``sigma`` may be re-estimated)
    sigma_limit: float = None       # LiDAR / depth: the limit points' own noise sigma (m), see residuals
    cal_parent: str = ""
    cal_child: str = ""
    model: str = ""         # camera only
    intrinsics: np.ndarray = None
    X: np.ndarray = None    # (n, 3) pattern-frame corners (rgb)
    uv: np.ndarray = None   # (n, 2) measured pixels (rgb)
    points: np.ndarray = None  # (n, 3) sensor-frame points (lidar/depth)
    is_limit: np.ndarray = None  # (n,) bool, limit (border) point
    limit_offset: np.ndarray = None  # (n,) m, expected inward offset of a limit point (0 elsewhere)
    q: np.ndarray = None    # (n, 3) the points in the calibration_child frame (Q applied once)
    limit_rows: np.ndarray = None  # indices of the limit points
    mom_ci: np.ndarray = None    # per-collection plane-point moments (see moments.py)
    mom_mean: np.ndarray = None
    mom: np.ndarray = None
    mom_n: np.ndarray = None
    ray: np.ndarray = None       # (n, 3) unit beam directions in the calibration_child frame
    w: np.ndarray = None         # (n,) residual weights (range weighting of plane rows; 1 elsewhere)
    plane_rows: np.ndarray = None
    plane_h: np.ndarray = None   # (n_plane, 4) [q - mean; 1] per plane point

    @property
    def units(self):
        return UNITS[self.modality]

    @property
    def is_camera(self):
        return self.modality == "rgb"


@dataclass
class Problem:
    """Everything the residuals need. ``collections`` are the dataset keys, in order."""
    collections: list
    sensors: list
    pattern: Pattern
    pattern_name: str
    pattern_fixed: bool
    W: np.ndarray           # (C, 4, 4) world -> pattern parent link
    world_link: str
    anchored_sensor: object
    options: Options
    dropped: dict = field(default_factory=dict)   # collection -> reason
    layout: object = None                          # residuals.Layout, set by build_problem

    def sensor(self, name):
        return next(s for s in self.sensors if s.name == name)


def _pattern_cfg(dataset, name):
    cfg = dataset.get("calibration_config") or {}
    pats = cfg.get("calibration_patterns")
    if pats is None and "calibration_pattern" in cfg:
        pats = {"pattern_1": cfg["calibration_pattern"]}
    if not pats:
        raise DatasetError("calibration_config: has no calibration_patterns")
    if name is None:
        name = next(iter(pats))
    if name not in pats:
        raise DatasetError(f"calibration_config.calibration_patterns: no pattern '{name}' (have {list(pats)})")
    return name, pats[name], cfg


def _select(dataset, options):
    sensors = list(dataset.get("sensors") or {})
    if not sensors:
        raise DatasetError("dataset: has no sensors")
    ckeys = sorted(dataset.get("collections") or {})
    if not ckeys:
        raise DatasetError("dataset: has no collections")
    if options.sensors is not None:
        unknown = [s for s in options.sensors if s not in sensors]
        if unknown:
            raise SelectionError(f"sensor selection names unknown sensors {unknown} (have {sensors})")
        sensors = [s for s in sensors if s in options.sensors]
    if options.collections is not None:
        ckeys = [c for c in ckeys if c in set(options.collections)]
    if not sensors:
        raise SelectionError("the sensor selection selects no sensor")
    if not ckeys:
        raise SelectionError("the collection selection selects no collection")
    return sensors, ckeys


def _labels(dataset, ckeys, sensors, pname, pattern, options):
    """{(c, s): label} of the detections to use, after -rpd; and {c: reason} of dropped collections."""
    use, dropped = {}, {}
    for c in ckeys:
        labels = ((dataset["collections"][c].get("labels") or {}).get(pname)) or {}
        for s in sensors:
            lab = labels.get(s) or {}
            if not lab.get("detected") or not lab.get("idxs"):
                continue
            modality = dataset["sensors"][s].get("modality")
            if options.remove_partial_detections and modality == "rgb" and len(lab["idxs"]) < pattern.n_corners:
                continue
            use[(c, s)] = lab
        seen = [s for s in sensors if (c, s) in use]
        if not seen:
            dropped[c] = "no selected sensor detected the pattern"
        elif not options.use_incomplete_collections and len(seen) < len(sensors):
            dropped[c] = "incomplete: not detected by " + ", ".join(s for s in sensors if s not in seen)
    for c in dropped:
        for s in sensors:
            use.pop((c, s), None)
    return use, dropped


def _sample(n, options, rng):
    r = float(options.sample_residuals or 1.0)
    if r >= 1.0:
        return np.arange(0, n, max(int(round(r)), 1))
    return np.sort(rng.choice(n, size=max(int(round(r * n)), 1), replace=False)) if n else np.arange(0)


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


def build_problem(dataset, load_data, options=None):
    """Problem from a loaded dataset dict.

    Parameters
    ----------
    dataset : dict
        As ``dataset.load_dataset`` returns it (docs/dataset.md).
    load_data : callable ``(collection_key, sensor_name) -> data``
        Reads a sensor's side file (point cloud array / depth image); unused for rgb and lidar2d.
    options : Options

    Raises
    ------
    DatasetError, SelectionError, CalibrationError
        Naming the key, sensor or collection at fault.
    """
    options = options or Options()
    pname, pcfg, cfg = _pattern_cfg(dataset, options.pattern)
    try:
        pattern = Pattern(pcfg, pname)
    except (KeyError, TypeError, ValueError) as exc:
        raise DatasetError(f"calibration_config.calibration_patterns.{pname}: incomplete ({exc})") from exc
    world = cfg.get("world_link") or "world"
    anchored = cfg.get("anchored_sensor") or None
    if anchored is not None and anchored not in (dataset.get("sensors") or {}):
        raise DatasetError(f"calibration_config.anchored_sensor: '{anchored}' is not a sensor of this dataset "
                           f"(have {list(dataset.get('sensors') or {})})")
    snames, ckeys = _select(dataset, options)
    if anchored is not None and anchored not in snames:
        raise SelectionError(f"the anchored sensor '{anchored}' is not among the selected sensors {snames}: "
                             "select it too (it fixes the gauge)")
    use, dropped = _labels(dataset, ckeys, snames, pname, pattern, options)
    ckeys = [c for c in ckeys if c not in dropped]
    if not ckeys:
        reasons = "; ".join(f"{c}: {r}" for c, r in list(dropped.items())[:5])
        raise DatasetError(f"no collection is left to calibrate with ({reasons}"
                           f"{'; ...' if len(dropped) > 5 else ''}); try -uic")
    rng = np.random.default_rng(options.seed)
    sensors = [_build_sensor(dataset, s, ckeys, use, pattern, pname, anchored, options, load_data, rng)
               for s in snames]
    link = pcfg.get("parent_link") or world
    W = np.array([chain_product(dataset["collections"][c].get("transforms") or {},
                                path_from_world(dataset["collections"][c].get("transforms") or {}, world, link,
                                                f"collections.{c}") if link != world else [],
                                f"collections.{c}") for c in ckeys])
    problem = Problem(ckeys, sensors, pattern, pname, bool(pcfg.get("fixed", False)), W, world, anchored,
                      options, dropped)
    from .residuals import Layout  # noqa: PLC0415 (residuals imports nothing from here; avoids a cycle)
    problem.layout = Layout(problem)
    return problem


def _build_sensor(dataset, name, ckeys, use, pattern, pname, anchored, options, load_data, rng):
    sd = dataset["sensors"][name]
    modality = sd.get("modality")
    if modality not in UNITS:
        raise DatasetError(f"sensors.{name}.modality: '{modality}' is not one of {sorted(UNITS)}")
    for key in ("calibration_parent", "calibration_child"):
        if not sd.get(key):
            raise DatasetError(f"sensors.{name}.{key}: missing")
    before, after, atomic = split_chain(sd, name)
    P, Q, ci, A0 = [], [], [], None
    X, uv, pts, lim, off = [], [], [], [], []
    for i, c in enumerate(ckeys):
        col = dataset["collections"][c]
        tfs = col.get("transforms") or {}
        where = f"collections.{c}"
        P.append(chain_product(tfs, before, where))
        Q.append(chain_product(tfs, after, where))
        if A0 is None:
            if atomic not in tfs:
                raise DatasetError(f"{where}.transforms: atomic transform '{atomic}' of sensor '{name}' is missing")
            A0 = tf_matrix(tfs[atomic], f"{where}.transforms.{atomic}")
        lab = use.get((c, name))
        if lab is None:
            continue
        lwhere = f"{where}.labels.{pname}.{name}"
        if modality == "rgb":
            ids, px = camera_corners(lab, pattern, lwhere)
            X.append(pattern.corners[ids])
            uv.append(px)
            ci.append(np.full(len(ids), i))
        else:
            board, limit = lidar_points(modality, lab, (col.get("data") or {}).get(name) or {}, load_data, c, name,
                                        sd.get("camera_info"), lwhere)
            loff = limit_offsets(board, limit) if options.limit_bias_correction else np.zeros(len(limit))
            board = board[_sample(len(board), options, rng)]
            p = np.vstack([board, limit])
            pts.append(p)
            lim.append(np.r_[np.zeros(len(board), bool), np.ones(len(limit), bool)])
            off.append(np.r_[np.zeros(len(board)), loff])
            ci.append(np.full(len(p), i))
    if not ci:
        raise DatasetError(f"sensor '{name}' has no detections of pattern '{pname}' in the selected collections "
                           f"({', '.join(ckeys[:5])}{', ...' if len(ckeys) > 5 else ''}); deselect it (-ssf)")
    sigma = float(options.sensor_sigma.get(name, options.sigma.get(modality, DEFAULT_SIGMA[modality])))
    if not sigma > 0:
        raise CalibrationError(f"noise sigma of sensor '{name}' must be > 0, got {sigma}")
    s = Sensor(name, modality, sigma, atomic, A0, np.array(P), np.array(Q), np.concatenate(ci),
               anchored=(name == anchored), cal_parent=sd["calibration_parent"], cal_child=sd["calibration_child"],
               sigma_limit=sigma)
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
    """Set a LiDAR / depth sensor's derived arrays (calibration_child-frame points, beams, plane
    moments) from its ``points``, ``is_limit``, ``ci`` and ``Q``."""
    order = np.argsort(s.ci, kind="stable")  # already sorted; keep it guaranteed
    assert np.all(order == np.arange(len(order)))
    s.q = np.einsum("nij,nj->ni", s.Q[s.ci, :3, :3], s.points) + s.Q[s.ci, :3, 3]
    s.limit_rows = np.flatnonzero(s.is_limit)
    plane = ~s.is_limit
    s.mom_ci, s.mom_mean, s.mom, s.mom_n = plane_moments(s.ci[plane], s.q[plane])
    s.plane_rows = np.flatnonzero(plane)
    s.plane_h = np.column_stack([s.q[plane] - s.mom_mean[np.searchsorted(s.mom_ci, s.ci[plane])],
                                 np.ones(len(s.plane_rows))])
    R = s.Q[s.ci, :3, :3]
    s.ray = np.einsum("nij,nj->ni", R, s.points / np.maximum(np.linalg.norm(s.points, axis=1), 1e-9)[:, None])
    s.w = np.ones(len(s.ci))
    s.weighted = False
    # one detection's limit points count as two measurements (one per side): along an edge they
    # share the beam grid's quantisation error
    n_lim = np.bincount(s.ci[s.is_limit], minlength=int(s.ci.max(initial=-1)) + 1)
    s.limit_factor = np.where(s.is_limit, np.sqrt(np.maximum(n_lim[s.ci] / 2.0, 1.0)), 1.0)
