"""calibrate's flags, each defined once: the argparse parser and ``--describe-flags`` come from here.

Every flag is a :class:`Flag` with its values (:class:`Value`: type, unit, bounds, choices, ...).
The parser converts and checks every value against its definition (finite numbers inside their
bounds, known choices, a save path that is not a directory, an output that is not the input) and
refuses a bad one with one line naming the flag and what it accepts, exit 2. Flags that ATOM's
calibrate has but that would do nothing here are refused the same way, with the reason.
"""
import argparse
import json
import math
import os
import sys
from dataclasses import dataclass, field

from ..optim import DEFAULT_SIGMA, DEPTH_NOISE, LIDAR_RESIDUALS, LOSSES, Options

__all__ = ["Value", "Flag", "GROUPS", "FLAGS", "UNSUPPORTED", "FlagParser", "build_parser",
           "describe_flags", "flag_by_dest", "check_relations", "parse_args"]

FORMAT = 1
_DEFAULTS = Options()
DATASET_FILTER = "ATOM dataset (*.json)"


def _quoted(text, limit=60):
    """``repr`` of a command-line value, at most ``limit`` characters."""
    return repr(text) if len(text) <= limit else repr(text[:limit - 3] + "...") + f" ({len(text)} characters)"


@dataclass(frozen=True)
class Value:
    """One value a flag takes.

    ``type`` is one of "int", "float", "choice", "path", "selection", "string". Numeric bounds are
    inclusive unless ``min_exclusive`` / ``max_exclusive``; numbers must be finite. A "path" in
    "save" mode must not be an existing directory; ``not_same_as`` names the dest of a path flag
    this one must not resolve to (an output overwriting the input).
    """

    metavar: str
    type: str
    unit: str = None
    min: float = None
    max: float = None
    min_exclusive: bool = False
    max_exclusive: bool = False
    choices: tuple = None
    suggested: object = None
    path_mode: str = None
    file_filter: str = None
    selects: str = None
    not_same_as: str = None

    def allowed(self):
        """What this value accepts, as words ("a finite number > 0", "one of: a, b")."""
        if self.type == "choice":
            return "one of: " + ", ".join(self.choices)
        if self.type not in ("int", "float"):
            return "a path" if self.type == "path" else "a string"
        kind = "an integer" if self.type == "int" else "a finite number"
        bounds = []
        if self.min is not None:
            bounds.append(f"{'>' if self.min_exclusive else '>='} {self.min:g}")
        if self.max is not None:
            bounds.append(f"{'<' if self.max_exclusive else '<='} {self.max:g}")
        return kind + (" " + " and ".join(bounds) if bounds else "") + (f" ({self.unit})" if self.unit else "")

    def convert(self, text):
        """The value of ``text``; ValueError (message: what is accepted) when it is not one."""
        if self.type in ("int", "float"):
            try:
                value = int(text) if self.type == "int" else float(text)
            except ValueError:
                raise ValueError(f"expected {self.allowed()}, got {_quoted(text)}") from None
            low = self.min is not None and (value <= self.min if self.min_exclusive else value < self.min)
            high = self.max is not None and (value >= self.max if self.max_exclusive else value > self.max)
            if (isinstance(value, float) and not math.isfinite(value)) or low or high:
                raise ValueError(f"expected {self.allowed()}, got {_quoted(text)}")
            return value
        if "\x00" in text:
            raise ValueError(f"expected {self.allowed()}, got text holding a NUL character")
        if self.type == "choice" and text not in self.choices:
            raise ValueError(f"expected {self.allowed()}, got {_quoted(text)}")
        if self.type == "path" and self.path_mode == "save" and os.path.isdir(text):
            raise ValueError(f"'{text}' is a directory; expected a file path")
        if not text and self.type != "selection":  # an empty selection means everything
            raise ValueError(f"expected {self.allowed()}, got an empty string")
        return text

    def describe(self):
        """The JSON form (every key always present)."""
        return {"metavar": self.metavar, "type": self.type, "unit": self.unit, "min": self.min,
                "max": self.max, "min_exclusive": self.min_exclusive, "max_exclusive": self.max_exclusive,
                "choices": list(self.choices) if self.choices else None, "suggested": self.suggested,
                "path_mode": self.path_mode, "file_filter": self.file_filter, "selects": self.selects}


@dataclass(frozen=True)
class Flag:
    """One calibrate flag: ``name`` as typed ("-sr"), ``long`` ("--sample_residuals"), its values
    (none for an on/off flag), the default used when it is absent (None: not used), its group."""

    name: str
    long: str
    group: str
    help: str
    values: tuple = field(default_factory=tuple)
    default: object = None
    required: bool = False

    @property
    def dest(self):
        return self.long[2:]

    @property
    def type(self):
        return self.values[0].type if self.values else "bool"

    @property
    def label(self):
        return f"{self.name} ({self.long})"

    def describe(self):
        """The JSON form (every key always present)."""
        default = False if not self.values else self.default
        return {"name": self.name, "long": self.long, "dest": self.dest, "group": self.group,
                "help": self.help, "required": self.required, "type": self.type,
                "default": list(default) if isinstance(default, tuple) else default,
                "values": [v.describe() for v in self.values]}


GROUPS = (("input", "Input"), ("selection", "Selection"), ("solver", "Solver"),
          ("noise", "Noise model"), ("output", "Output"))


def _path(metavar, mode, file_filter, **kw):
    return Value(metavar, "path", path_mode=mode, file_filter=file_filter, **kw)


def _number(metavar, kind, unit=None, suggested=None, **kw):
    return Value(metavar, kind, unit=unit, suggested=suggested, **kw)


def _choice(metavar, choices, suggested):
    return Value(metavar, "choice", choices=tuple(choices), suggested=suggested)


F = Flag
FLAGS = (
    F("-json", "--json_file", "input", "The ATOM dataset (dataset.json) to calibrate from.",
      (_path("FILE", "open", DATASET_FILTER),), required=True),
    F("-gt", "--ground_truth", "input", "The true robot (URDF / xacro) or a ground_truth.json: "
      "the results then include each sensor's error against it.",
      (_path("FILE", "open", "Ground truth (*.urdf *.xacro *.json)"),)),
    F("-ssf", "--sensor_selection_function", "selection", "Sensors to use, e.g. "
      "\"lambda name: name in ['lidar3d', 'hand_camera']\" or a list of names (parsed safely, never run).",
      (Value("SELECTION", "selection", selects="sensors"),)),
    F("-csf", "--collection_selection_function", "selection", "Collections to use, e.g. "
      "\"lambda name: int(name) > 5\" or \"0-9,12\" (parsed safely, never run).",
      (Value("SELECTION", "selection", selects="collections"),)),
    F("-uic", "--use_incomplete_collections", "selection",
      "Keep collections in which not every sensor detected the pattern (by default they are removed)."),
    F("-rpd", "--remove_partial_detections", "selection",
      "Remove camera detections that do not contain every corner of the pattern."),
    F("-pattern", "--pattern", "selection", "Use only this calibration pattern, by name (default: every pattern, "
      "as -psf).", (Value("NAME", "string"),)),
    F("-psf", "--pattern_selection_function", "selection", "Patterns to use together (fixed and moving ones), e.g. "
      "\"lambda name: name in ['pattern_1', 'wall_board']\" or a list of names (parsed safely, never run). "
      "'all': every pattern.", (Value("SELECTION", "string"),), default="all"),
    F("-jsf", "--joint_selection_function", "selection", "Joints to calibrate, among calibration_config.joints, "
      "e.g. \"lambda name: name in ['elbow_joint']\", a list of names, or 'none' (parsed safely, never run). "
      "'all': every listed joint.", (Value("SELECTION", "string"),), default="all"),
    F("-jpsf", "--joint_parameter_selection_function", "selection", "Joint parameters to calibrate, among each "
      "joint's params_to_calibrate (origin_x ... origin_yaw, position_bias), e.g. \"lambda name: name == "
      "'position_bias'\", a list, or 'none' (parsed safely, never run); 'all': every listed one.",
      (Value("SELECTION", "string"),), default="all"),
    F("-atsf", "--additional_tf_selection_function", "selection", "Additional transforms to calibrate, among "
      "calibration_config.additional_tfs, e.g. \"lambda name: name in ['pattern_mount']\", a list, or 'none' "
      "(parsed safely, never run); 'all': every listed one.", (Value("SELECTION", "string"),), default="all"),
    F("-ap", "--anchor_patterns", "selection", "Hold every pattern at its recorded pose (its <parent_link>-<link> "
      "transform in each collection, e.g. a board in the robot description) instead of estimating it."),
    F("-as", "--anchor_sensors", "selection", "Hold these sensors' atomic transforms at their recorded values, "
      "besides calibration_config.anchored_sensor, e.g. 'hand_camera' or 'hand_camera,world_camera' "
      "(parsed safely, never run).", (Value("SENSORS", "string"),)),
    F("-loss", "--loss", "solver", "Robust loss applied to the normalised residuals; 'linear' is plain "
      "least squares.", (_choice("LOSS", LOSSES, "huber"),), default=_DEFAULTS.loss),
    F("-fs", "--f_scale", "solver", "Scale of the robust loss, in sigmas: residuals beyond it are "
      "down-weighted.", (_number("SIGMAS", "float", "sigma", 2.0, min=0.0, min_exclusive=True),),
      default=_DEFAULTS.f_scale),
    F("-mi", "--max_iterations", "solver", "Maximum number of solver iterations.",
      (_number("N", "int", None, 200, min=1),), default=_DEFAULTS.max_iterations),
    F("-lr", "--lidar_residual", "solver", "LiDAR board points: 'range' = error along the beam (maximum "
      "likelihood for range noise); 'plane' = point-to-plane distance (fastest, biased by noisy points' "
      "in-plane error); 'plane_weighted' = point-to-plane / cos(incidence).",
      (_choice("MODE", LIDAR_RESIDUALS, "plane"),), default=_DEFAULTS.lidar_residual),
    F("-oi", "--optimize_intrinsics", "solver", "Also estimate every camera's intrinsics "
      "(fx, fy, cx, cy and distortion)."),
    F("-sr", "--sample_residuals", "solver", "LiDAR points kept: a fraction in (0, 1] chosen at random "
      "(seeded by -ss), or a stride > 1 (every n-th point).",
      (_number("FRACTION", "float", None, 0.5, min=0.0, min_exclusive=True),),
      default=_DEFAULTS.sample_residuals),
    F("-ss", "--sample_seed", "solver", "Seed of the random choices (-sr sampling and -nig).",
      (_number("SEED", "int", None, 0, min=0),)),
    F("-nig", "--noisy_initial_guess", "solver", "Perturb every non-anchored sensor's initial guess by "
      "this translation and rotation (random directions, seeded by -ss), to test convergence.",
      (_number("TRANSLATION", "float", "m", 0.1, min=0.0),
       _number("ROTATION", "float", "rad", 0.1745, min=0.0))),
    F("-nor", "--no_outlier_rejection", "solver", "Keep gross detections: by default a collection x sensor "
      "detection whose RMS exceeds -ot times its sensor's typical detection RMS is dropped and the problem "
      "re-solved; with this the result is 'converged with outliers: ...' (exit code 3)."),
    F("-ot", "--outlier_threshold", "solver", "A detection is gross when its RMS exceeds this many times its "
      "sensor's typical detection RMS (the median over its detections, in sigmas).",
      (_number("SIGMAS", "float", "sigma", 10.0, min=1.0),),
      default=_DEFAULTS.outlier_threshold),
    F("-fns", "--fixed_noise_sigmas", "noise", "Weight the residuals with -rgb_sigma / -lidar_sigma as given; "
      "by default they are starting values and each sensor's noise is estimated from its residuals."),
    F("-rgb_sigma", "--rgb_sigma", "noise", "Camera corner noise (one standard deviation): where each "
      "camera's estimate starts (kept as given with -fns).",
      (_number("PX", "float", "px", DEFAULT_SIGMA["rgb"], min=0.0, min_exclusive=True),),
      default=DEFAULT_SIGMA["rgb"]),
    F("-lidar_sigma", "--lidar_sigma", "noise", "LiDAR and depth range noise (one standard deviation): where "
      "each sensor's estimate starts (kept as given with -fns).",
      (_number("M", "float", "m", DEFAULT_SIGMA["lidar3d"], min=0.0, min_exclusive=True),),
      default=DEFAULT_SIGMA["lidar3d"]),
    F("-dnm", "--depth_noise_model", "noise", "Depth cameras' noise: 'quadratic' grows with the square of the "
      "depth (as structured-light and time-of-flight cameras; the estimated sigma is then the noise on the optical "
      "axis at 1 m), 'constant' is the same at every depth.", (_choice("MODEL", DEPTH_NOISE, "constant"),),
      default=_DEFAULTS.depth_noise),
    F("-ox", "--output_xacro", "output", "Write the calibrated robot description (URDF / xacro) here.",
      (_path("FILE", "save", "Robot description (*.urdf *.xacro)", not_same_as="json_file"),)),
    F("-oj", "--output_json", "output", "Write the dataset with the optimised transforms here "
      "(not over the input dataset).", (_path("FILE", "save", DATASET_FILTER, not_same_as="json_file"),)),
    F("-rf", "--results_file", "output", "Write the machine-readable results (JSON) here.",
      (_path("FILE", "save", "Results (*.json)", not_same_as="json_file"),)),
    F("-v", "--verbose", "output", "Print the problem (collections, sensors, removed collections) and "
      "the per-collection table."),
    F("-vo", "--view_optimization", "output", "Print one line per solver iteration."),
    F("-rv", "--ros_visualization", "output", "While it runs and for 2 s after, publish every sensor's current "
      "estimate on /tf as frame calibrated/<child_link> (parent: its parent_link) and axes with names on "
      "/calibrate/markers; needs a running ROS master."),
)

# ATOM's flags that would do nothing here: refused with the reason.
_NO_MARKERS = "calibrate draws no initial-pose ghost; -rv shows every sensor's frame as it is calibrated"
UNSUPPORTED = (
    ("-si", "--show_images", "calibrate opens no image windows"),
    ("-ipg", "--initial_pose_ghost", _NO_MARKERS),
    ("-phased", "--phased_execution", "calibrate runs straight through; stop it with Ctrl-C or SIGTERM "
                                      "(the best iterate is still written)"),
    ("-ajf", "--all_joints_fixed", "calibrate draws no robot meshes (each collection's recorded joint positions "
                                    "are always used)"),
)


def flag_by_dest(dest):
    """The :class:`Flag` whose dest is ``dest`` (KeyError if none)."""
    for f in FLAGS:
        if f.dest == dest:
            return f
    raise KeyError(dest)


def describe_flags():
    """The ``--describe-flags`` document (a dict; see the panel's reader)."""
    return {"program": "calibrate", "format": FORMAT,
            "groups": [{"id": i, "title": t} for i, t in GROUPS],
            "flags": [f.describe() for f in FLAGS]}


class FlagParser(argparse.ArgumentParser):
    """argparse that reports a bad command line as one line on stderr, exit 2."""

    def error(self, message):
        self.exit(2, f"{self.prog}: {message} (see {self.prog} -h)\n")


class _Values(argparse.Action):
    """Converts and checks each value against its :class:`Value` definition."""

    def __init__(self, option_strings, dest, flag=None, **kw):
        self.flag = flag
        super().__init__(option_strings, dest, **kw)

    def __call__(self, parser, namespace, values, option_string=None):
        texts = values if isinstance(values, list) else [values]
        out = []
        for value, text in zip(self.flag.values, texts):
            try:
                out.append(value.convert(text))
            except ValueError as exc:
                parser.error(f"{self.flag.label}: {exc}")
        setattr(namespace, self.dest, out if len(self.flag.values) > 1 else out[0])


class _Refuse(argparse.Action):
    def __init__(self, option_strings, dest, why="", **kw):
        self.why = why
        super().__init__(option_strings, dest, nargs=0, help=argparse.SUPPRESS, **kw)

    def __call__(self, parser, namespace, values, option_string=None):
        parser.exit(2, f"{parser.prog}: {self.option_strings[0]} ({self.option_strings[1]}) is not supported: "
                       f"{self.why}\n")


class _Describe(argparse.Action):
    def __init__(self, option_strings, dest, **kw):
        super().__init__(option_strings, dest, nargs=0, default=argparse.SUPPRESS,
                         help="Print every flag's definition as one JSON object and exit.")

    def __call__(self, parser, namespace, values, option_string=None):
        sys.stdout.write(json.dumps(describe_flags()) + "\n")
        sys.stdout.flush()
        parser.exit(0)


def _help(flag):
    text = flag.help.replace("%", "%%")
    if flag.values and flag.default is not None:
        unit = flag.values[0].unit
        text += f" Default {flag.default}{' ' + unit if unit and unit != 'sigma' else ''}."
    if flag.values and flag.values[0].type in ("int", "float", "choice"):
        text += f" Accepts {', '.join(v.allowed() for v in flag.values)}."
    return text


def build_parser():
    """The calibrate command line parser, built from :data:`FLAGS`."""
    p = FlagParser(prog="calibrate", description="Optimise every sensor's atomic transform from an "
                   "ATOM dataset (sparse Levenberg-Marquardt with analytic Jacobians).")
    p.add_argument("--describe-flags", action=_Describe)
    titles = dict(GROUPS)
    groups = {g: p.add_argument_group(titles[g]) for g, _ in GROUPS}
    for f in FLAGS:
        g = groups[f.group]
        if not f.values:
            g.add_argument(f.name, f.long, action="store_true", help=_help(f))
            continue
        metavar = tuple(v.metavar for v in f.values) if len(f.values) > 1 else f.values[0].metavar
        g.add_argument(f.name, f.long, action=_Values, flag=f, nargs=len(f.values) if len(f.values) > 1 else None,
                       metavar=metavar, default=f.default, required=f.required, help=_help(f))
    for name, long, why in UNSUPPORTED:
        p.add_argument(name, long, action=_Refuse, why=why)
    return p


def check_relations(parser, args):
    """The checks that involve two flags (an output path that is an input path)."""
    for f in FLAGS:
        for v in f.values:
            mine, other = getattr(args, f.dest, None), getattr(args, v.not_same_as or "", None)
            if v.not_same_as and mine and other and os.path.realpath(mine) == os.path.realpath(other):
                o = flag_by_dest(v.not_same_as)
                parser.error(f"{f.label}: '{mine}' is the input {o.label}; write the output elsewhere")


def parse_args(argv):
    """Parsed and checked flags (argparse.Namespace); exits 2 with one line on a bad command line."""
    parser = build_parser()
    args = parser.parse_args(argv)
    check_relations(parser, args)
    return args
