"""Build the calibration problem from a dataset: sensors, patterns, views, calibrated factors.

A *view* is one collection x one pattern. Every sensor's data frame is reached from the world
through a :class:`~.chains.Chain` of recorded transforms and calibrated *factors* (sensors' atomic
transforms, additional transforms, joints); so is every pattern's parent link, followed by the
pattern's pose ``B`` (one per view; one for all views of a ``fixed`` pattern; the recorded one of
an anchored pattern, ``-ap``). Pure numpy; never imports rospy.
"""
from dataclasses import dataclass, field

import numpy as np

from ..errors import DatasetError, SelectionError
from ..geometry import Pattern
from .chains import Chain
from .factors import AdditionalTf, PatternInfo, anchored_sensors, calibrated_factors, pattern_info  # noqa: F401
from .joints import PARAMS
from .sensors import DEFAULT_SIGMA, UNITS, build_sensor, finish_lidar, limit_offsets  # noqa: F401 (re-exported)

# LiDAR board-point residuals: "range" (error along the beam, ML for range noise, per point),
# "plane" (point-to-plane distance, summed by moments: fastest), "plane_weighted" (/ cos, moments + IRLS)
LIDAR_RESIDUALS = ("range", "plane", "plane_weighted")
DEPTH_NOISE = ("quadratic", "constant")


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
        ``-nig``: metres and radians added to every non-anchored sensor's initial atomic transform
        (and every additional transform's).
    loss : {"linear", "huber", "soft_l1"}; f_scale : float (in sigmas)
    estimate_noise : bool
        Estimate every sensor's noise sigma from its residuals (starting from ``sigma``).
    reject_outliers : bool; outlier_threshold : float (robust sigmas)
        Drop gross collection x sensor detections and re-solve (see :mod:`.verdict`).
    patterns : list of str or None
        ``-psf``: the patterns to use together (None: every pattern; ``pattern``: only that one).
    anchor_patterns : bool
        ``-ap``: hold every pattern at its recorded pose (``<parent_link>-<link>`` in the transforms).
    anchored_sensors : list of str
        ``-as``: sensors held at their recorded atomic transforms, besides the dataset's anchored one.
    joints, joint_params, additional_tfs : list of str or None
        ``-jsf`` / ``-jpsf`` / ``-atsf``: which of ``calibration_config.joints`` (and of their
        ``params_to_calibrate``) and ``additional_tfs`` to calibrate (None: all of them).
    description : callable or None
        Returns the robot description (geometry Robot): a joint's type and axis when the dataset
        does not record them (None: the description the dataset names).
    depth_noise : {"quadratic", "constant"}
        ``-dnm``: a depth camera's noise grows with the square of the depth (its ``sigma`` is the
        noise on the optical axis at 1 m), or is the same everywhere.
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
    patterns: object = None
    anchor_patterns: bool = False
    anchored_sensors: object = None
    joints: object = None
    joint_params: object = None
    additional_tfs: object = None
    description: object = None
    depth_noise: str = "quadratic"
    collections: object = None
    sensors: object = None


@dataclass
class Problem:
    """Everything the residuals need.

    ``collections`` are the dataset keys in use, in order; ``views`` (V, 2) the (collection index,
    pattern index) of every view, collection-major; every sensor's ``ci`` indexes ``views``."""
    collections: list
    sensors: list
    patterns: list
    views: np.ndarray
    world_link: str
    anchored_sensor: object
    options: Options
    joints: dict = field(default_factory=dict)
    tfs: dict = field(default_factory=dict)
    dropped: dict = field(default_factory=dict)   # collection -> reason
    layout: object = None                          # state.Layout, set by build_problem

    def sensor(self, name):
        return next(s for s in self.sensors if s.name == name)

    @property
    def view_collection(self):
        return self.views[:, 0]

    @property
    def view_pattern(self):
        return self.views[:, 1]

    def pattern_views(self, name):
        """Indices of the views of pattern ``name``."""
        k = next(i for i, p in enumerate(self.patterns) if p.name == name)
        return np.flatnonzero(self.views[:, 1] == k)

    def view_label(self, v):
        """``{"collection": key}`` (plus ``"pattern"`` when several patterns are used) of view ``v``."""
        out = {"collection": self.collections[int(self.views[v, 0])]}
        if len(self.patterns) > 1:
            out["pattern"] = self.patterns[int(self.views[v, 1])].name
        return out

    def view_index(self, collection, pattern=None):
        c = self.collections.index(collection)
        k = 0 if pattern is None else next(i for i, p in enumerate(self.patterns) if p.name == pattern)
        hit = np.flatnonzero((self.views[:, 0] == c) & (self.views[:, 1] == k))
        if not len(hit):
            raise KeyError((collection, pattern))
        return int(hit[0])

    # single-pattern shorthands
    @property
    def pattern(self):
        return self.patterns[0].pattern

    @property
    def pattern_name(self):
        return self.patterns[0].name

    @property
    def pattern_fixed(self):
        """No pattern has per-view poses."""
        return not any(p.per_view for p in self.patterns)

    @property
    def anchored(self):
        return [s.name for s in self.sensors if s.anchored]


def _patterns_cfg(cfg, options):
    pats = cfg.get("calibration_patterns")
    if pats is None and "calibration_pattern" in cfg:
        pats = {"pattern_1": cfg["calibration_pattern"]}
    if not pats:
        raise DatasetError("calibration_config: has no calibration_patterns")
    if options.pattern is not None and options.patterns is not None:
        raise SelectionError("-pattern and -psf both select patterns: use one")
    names = list(pats)
    chosen = [options.pattern] if options.pattern is not None else (list(options.patterns) if options.patterns
                                                                    is not None else names)
    unknown = [p for p in chosen if p not in pats]
    if unknown:
        raise DatasetError(f"calibration_config.calibration_patterns: no pattern {', '.join(map(repr, unknown))} "
                           f"(have {names})")
    if not chosen:
        raise SelectionError("the pattern selection selects no pattern")
    return [(p, pats[p]) for p in names if p in chosen]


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


def _labels(dataset, ckeys, sensors, pats, options):
    """{(c, pattern, s): label} of the detections to use, after -rpd; {c: reason} of dropped collections."""
    use, dropped = {}, {}
    for c in ckeys:
        missed = []
        for pname, pattern in pats:
            labels = ((dataset["collections"][c].get("labels") or {}).get(pname)) or {}
            for s in sensors:
                lab = labels.get(s) or {}
                ok = lab.get("detected") and lab.get("idxs")
                if ok and options.remove_partial_detections and dataset["sensors"][s].get("modality") == "rgb":
                    ok = len(lab["idxs"]) >= pattern.n_corners
                if ok:
                    use[(c, pname, s)] = lab
                else:
                    missed.append(s if len(pats) == 1 else f"{s} ({pname})")
        if not any(k[0] == c for k in use):
            dropped[c] = "no selected sensor detected the pattern" + ("s" if len(pats) > 1 else "")
        elif not options.use_incomplete_collections and missed:
            dropped[c] = "incomplete: not detected by " + ", ".join(missed)
    return {k: v for k, v in use.items() if k[0] not in dropped}, dropped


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
        Naming the key, sensor, joint or collection at fault.
    """
    from .state import Layout  # noqa: PLC0415
    options = options or Options()
    cfg = dataset.get("calibration_config") or {}
    pats = _patterns_cfg(cfg, options)
    world = cfg.get("world_link") or "world"
    snames, ckeys = _select(dataset, options)
    anchored_cfg, anchored = anchored_sensors(dataset, cfg, snames, options)
    try:
        plain = [(n, Pattern(p, n)) for n, p in pats]
    except (KeyError, TypeError, ValueError) as exc:
        raise DatasetError(f"calibration_config.calibration_patterns: incomplete ({exc})") from exc
    use, dropped = _labels(dataset, ckeys, snames, plain, options)
    ckeys = [c for c in ckeys if c not in dropped]
    if not ckeys:
        reasons = "; ".join(f"{c}: {r}" for c, r in list(dropped.items())[:5])
        raise DatasetError(f"no collection is left to calibrate with ({reasons}"
                           f"{'; ...' if len(dropped) > 5 else ''}); try -uic")
    factors, joints, tfs = calibrated_factors(dataset, cfg, ckeys, snames, anchored, options)
    patterns = [pattern_info(dataset, world, ckeys, n, p, factors, options) for n, p in pats]
    views = np.array([(i, k) for i, c in enumerate(ckeys) for k, p in enumerate(patterns)
                      if any((c, p.name, s) in use for s in snames)], dtype=int).reshape(-1, 2)
    rng = np.random.default_rng(options.seed)
    tfs_list = [dataset["collections"][c].get("transforms") or {} for c in ckeys]
    sensors = []
    for s in snames:
        sd = dataset["sensors"][s]
        modality = sd.get("modality")
        if modality not in UNITS:
            raise DatasetError(f"sensors.{s}.modality: '{modality}' is not one of {sorted(UNITS)}")
        for key in ("calibration_parent", "calibration_child"):
            if not sd.get(key):
                raise DatasetError(f"sensors.{s}.{key}: missing")
        keys = [c["key"] if isinstance(c, dict) else str(c) for c in sd.get("chain") or []]
        atomic = f"{sd['calibration_parent']}-{sd['calibration_child']}"
        if atomic not in keys:
            raise DatasetError(f"sensors.{s}.chain: does not contain the atomic transform '{atomic}' (chain is {keys})")
        chain = Chain.build(keys, factors.get, ckeys, tfs_list, f"sensor '{s}' chain")
        sensors.append(build_sensor(dataset, s, ckeys, views, use, patterns, chain, s in anchored, options,
                                    load_data, rng))
    problem = Problem(ckeys, sensors, patterns, views, world, anchored_cfg, options, joints, tfs, dropped)
    problem.layout = Layout(problem)
    return problem


__all__ = ["Options", "Problem", "PatternInfo", "AdditionalTf", "build_problem", "finish_lidar", "limit_offsets",
           "DEFAULT_SIGMA", "UNITS", "LIDAR_RESIDUALS", "DEPTH_NOISE", "PARAMS"]
