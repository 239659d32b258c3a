"""``rosrun atom_rviz_calibration calibrate -json DATASET [flags]``: the calibrate command.

The flags of ATOM's calibrate plus a few newer ones, defined once in :mod:`.flags`. Selections
(``-ssf`` / ``-csf``) go through the safe selection parser, never ``eval``. Progress is printed,
and published latched on ``/calibrate/progress`` when a ROS master is up (:mod:`.progress`).
SIGINT / SIGTERM stop the solver; the best iterate is still written. With ``-rv`` every sensor's
estimate is shown in RViz while it runs and for 2 s after (:mod:`..nodes.live_view`).
Exit codes: 0 converged, 1 failed (solve failed / unobservable / export failed), 2 bad input,
3 converged with gross residuals left (see optim.verdict), 4 internal error (a bug: one line, the
results file still written), 130 stopped.
"""
import json
import os
import signal
import sys
import time
import traceback

from ..config import MODALITIES
from ..dataset import select_collections, select_sensors
from ..errors import AtomError, CalibrationError, DatasetError, SelectionError, UnobservableError  # noqa: F401 (tests)
from ..fileio import atomic_write_bytes
from ..geometry import Robot
from ..optim import (EXIT_CODES, RMS_NOTE, Options, build_problem, calibrate, collection_table, covariance, evaluate,
                     failure_dict, initial_state, optimised_dataset, params_table, results_dict, sensor_table,
                     transform_sigmas, verdict_lines, write_dataset, write_urdf)
from ..optim.camera import CameraModelError
from ..optim.export import description_candidates, description_path
from ..optim.joints import PARAMS as JOINT_PARAMS
from . import flags
from .loading import read_dataset, read_truth, read_truth_params
from .progress import make_progress


EXIT_INTERNAL = 4  # a bug (exit codes 0-3 and 130 are the solve's, see optim.EXIT_CODES)


def build_parser():
    """The calibrate parser (built from the flag definitions in :mod:`.flags`)."""
    return flags.build_parser()


def parse_args(argv):
    """Parsed and checked flags (argparse.Namespace); exits 2 with one line on a bad command line."""
    return flags.parse_args(argv)


def _load(path):
    """(dataset dict, folder, load_data callable) of the dataset file at ``path``."""
    return read_dataset(path)


def select_names(text, names, what, flag):
    """Names chosen by a selection (the sensor selection's syntax; ``none`` chooses nothing), in
    the order of ``names``; SelectionError naming ``flag`` and ``what`` otherwise."""
    if isinstance(text, str) and text.strip().lower() == "none":
        return []
    try:
        return select_sensors(text, names)
    except SelectionError as exc:
        msg = str(exc).replace("sensor selection", f"{flag}: {what} selection").replace("unknown sensor", f"unknown {what}")
        raise SelectionError(msg.replace("no sensor; sensors:", f"no {what}; {what}s:").replace("; sensors:", f"; {what}s:")) from None


def _description(dataset, folder):
    """A loader of the dataset's robot description (for joints whose type and axis it does not record)."""
    def load():
        path = description_path(dataset, folder)
        if path is None:
            raise DatasetError("calibration_config.description_file does not resolve to a readable file (tried "
                               f"{', '.join(description_candidates(dataset, folder)) or 'nothing'})")
        return Robot.from_file(path)
    return load


def options_from_args(args, dataset, folder=None):
    """Options from the flags; selections through the safe parser (SelectionError if bad)."""
    sensors = collections = None
    names = list(dataset.get("sensors") or {})
    if args.sensor_selection_function:
        sensors = select_sensors(args.sensor_selection_function, names)
    if args.collection_selection_function:
        collections = select_collections(args.collection_selection_function, sorted(dataset.get("collections") or {}))
    cfg = dataset.get("calibration_config") or {}
    picks = {}
    for dest, flag, what, pool in (
            ("pattern_selection_function", "-psf", "pattern", list(cfg.get("calibration_patterns") or {})),
            ("joint_selection_function", "-jsf", "joint", list(cfg.get("joints") or {})),
            ("joint_parameter_selection_function", "-jpsf", "joint parameter", list(JOINT_PARAMS)),
            ("additional_tf_selection_function", "-atsf", "additional transform", list(cfg.get("additional_tfs") or {}))):
        text = getattr(args, dest, None)
        everything = text is None or text.strip().lower() in ("", "all")
        picks[dest] = None if everything else select_names(text, pool, what, flag)
    anchored = select_names(args.anchor_sensors, names, "sensor", "-as") if args.anchor_sensors else None
    sigma = {m: args.rgb_sigma if m == "rgb" else args.lidar_sigma for m in MODALITIES}  # px for cameras, else m
    return Options(sigma=sigma, optimize_intrinsics=args.optimize_intrinsics,
                   use_incomplete_collections=args.use_incomplete_collections,
                   remove_partial_detections=args.remove_partial_detections, sample_residuals=args.sample_residuals,
                   seed=args.sample_seed, noisy_initial_guess=tuple(args.noisy_initial_guess or (0.0, 0.0)),
                   loss=args.loss, f_scale=args.f_scale, max_iterations=args.max_iterations, pattern=args.pattern,
                   lidar_residual=args.lidar_residual, estimate_noise=not args.fixed_noise_sigmas,
                   reject_outliers=not args.no_outlier_rejection, outlier_threshold=args.outlier_threshold,
                   sensors=sensors, collections=collections, patterns=picks["pattern_selection_function"],
                   joints=picks["joint_selection_function"], joint_params=picks["joint_parameter_selection_function"],
                   additional_tfs=picks["additional_tf_selection_function"], anchor_patterns=args.anchor_patterns,
                   anchored_sensors=anchored, description=_description(dataset, folder),
                   depth_noise=args.depth_noise_model)


def _write_results(path, res):
    """Write the results JSON (creating its folder); an OSError names the flag and the path."""
    if path:
        try:
            os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
            atomic_write_bytes(os.path.abspath(path), json.dumps(res, indent=1, default=str).encode())
        except (OSError, ValueError) as exc:
            raise OSError(f"-rf (--results_file): cannot write '{path}': {exc}") from None


def _final(progress, status, message, it=0, total=0.0, rms=None, units=None, elapsed=0.0):
    progress({"iteration": it, "total_error": total, "sensor_rms": rms or {}, "units": units or {},
              "elapsed": elapsed, "status": status, "message": message})


class _View:
    """``-rv``: the live view, started once the problem is built (None of it without the flag)."""

    def __init__(self):
        self.live = None

    @staticmethod
    def check():
        """None, or the one-line reason why -rv cannot publish (no rospy, no master)."""
        from ..nodes import live_view  # noqa: PLC0415 (rospy only with -rv)
        return live_view.master_error()

    def start(self, problem, state):
        """Start publishing ``state``'s estimate."""
        from ..nodes import live_view  # noqa: PLC0415
        self.live = live_view.LiveView(problem)
        self.live.update(state.A)

    def progress(self, rec):
        if self.live is not None and rec.get("state") is not None:
            self.live.update(rec["state"].A)

    def finish(self, state=None):
        if self.live is not None:
            self.live.finish(None if state is None else state.A)
            self.live = None


def run(args, progress=None, stop=None, view=None):
    """Run a calibration from parsed flags. Returns ``(exit_code, results dict)``.

    ``view`` (a :class:`_View`, with ``-rv``) is started once the problem is built and gets every
    estimate; the caller calls its ``finish``.
    """
    progress = progress or (lambda rec: None)
    try:
        dataset, folder, load_data = _load(args.json_file)
        why = view.check() if view is not None else None
        if why:
            _final(progress, "failed", why)
            return 2, failure_dict(why, code=2)
        options = options_from_args(args, dataset, folder)
        problem = build_problem(dataset, load_data, options)
        truth = read_truth(args.ground_truth, dataset) if args.ground_truth else None
        truth_params = read_truth_params(args.ground_truth, dataset) if args.ground_truth else None
    except (AtomError, CameraModelError) as exc:  # bad input: one message naming what is wrong
        _final(progress, "failed", str(exc))
        return 2, failure_dict(str(exc), code=2)
    if args.verbose:
        pats = ", ".join(f"{p.name} ({'anchored' if p.anchored else 'fixed' if p.fixed else 'one pose per collection'})"
                         for p in problem.patterns)
        print(f"{len(problem.collections)} collections, sensors {[s.name for s in problem.sensors]}, "
              f"anchored {problem.anchored or None}, pattern{'s' if len(problem.patterns) > 1 else ''} {pats}")
        for name, jm in problem.joints.items():
            print(f"  joint {name} ({jm.type}): {', '.join(jm.param_names)}")
        for name, tf in problem.tfs.items():
            print(f"  additional transform {name}: {tf.parent} -> {tf.child}")
        for c, why in problem.dropped.items():
            print(f"  removed collection {c}: {why}")
    state0 = initial_state(problem)
    if view is not None:
        view.start(problem, state0)
        shown = progress

        def progress(rec):  # noqa: F811 (the live view gets every estimate too)
            shown(rec)
            view.progress(rec)
    try:
        outcome = calibrate(problem, state0, progress=progress, should_stop=stop)
    except (UnobservableError, CalibrationError) as exc:
        _final(progress, "failed", str(exc))
        return 1, failure_dict(str(exc))
    problem, result = outcome.problem, outcome.result
    if view is not None and view.live is not None:
        view.live.update(result.state.A)
    cov, sigma2 = covariance(problem, evaluate(problem, result.state, jac=True), options.loss, options.f_scale)
    blocks = evaluate(problem, result.state, moments=False)  # every residual, for the tables
    outputs, errors, notes = _export(args, dataset, folder, problem, result.state)
    res = results_dict(problem, result, blocks, transform_sigmas(problem, cov), truth, outputs,
                       extra={"residual_variance_factor": sigma2}, outcome=outcome, cov=cov, truth_params=truth_params)
    res["warnings"] += notes
    if errors:  # the estimate may be fine, but what was asked for is not there
        res["outputs"]["errors"] = errors
        res.update(status="failed", verdict="failed", exit_code=EXIT_CODES["failed"],
                   message=res["message"] + "; export failed: " + "; ".join(errors.values()))
        last = result.history[-1] if result.history else {}
        _final(progress, "failed", res["message"], result.iterations, last.get("total_error", 0.0),
               last.get("sensor_rms"), last.get("units"), result.elapsed)
    return res["exit_code"], res


def _export(args, dataset, folder, problem, state):
    """Write -oj and -ox (each on its own: one failing does not stop the other).

    Returns ``(outputs, errors, notes)``: {"json" / "urdf": absolute path, "urdf_written_as"},
    {"json" / "urdf": reason} and what -ox left out."""
    outputs, errors, notes = {}, {}, []
    if args.output_json:
        try:
            write_dataset(optimised_dataset(dataset, problem, state), args.output_json, folder)
            outputs["json"] = os.path.abspath(args.output_json)
        except AtomError as exc:
            errors["json"] = str(exc)
    if args.output_xacro:
        try:
            how, notes = write_urdf(dataset, problem, state, args.output_xacro, base_dir=folder)
            outputs["urdf"] = os.path.abspath(args.output_xacro)
            outputs["urdf_written_as"] = how  # "edited": the description's text; "expanded": the URDF
        except AtomError as exc:
            errors["urdf"] = str(exc)
    return outputs, errors, notes


def main(argv=None):
    """The command: SIGINT / SIGTERM stop the solve (results still written) while it runs; the
    previous handlers are back when it returns (so it can run inside another program)."""
    stopped = {"flag": False}

    def on_signal(signum, frame):  # noqa: ARG001
        stopped["flag"] = True
    previous = {sig: signal.signal(sig, on_signal) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        return _main(sys.argv[1:] if argv is None else argv, stopped)
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def _main(argv, stopped):
    args = parse_args(argv)
    t0 = time.monotonic()
    progress = make_progress(args)
    view = _View() if args.ros_visualization else None
    try:
        code, res = run(args, progress=progress, stop=lambda: stopped["flag"], view=view)
    except Exception as exc:  # noqa: BLE001 - a bug: still one line, and the -rf file
        if args.verbose:
            traceback.print_exc()
        code = EXIT_INTERNAL
        res = failure_dict(f"internal error (please report it): {type(exc).__name__}: {exc}", code=code)
        _final(progress, "failed", res["message"])
    if res.get("sensors"):
        print(sensor_table(res))
        params = params_table(res)
        if params:
            print(params)
        if args.verbose:
            print(collection_table(res))
        print(RMS_NOTE)
        for w in res.get("warnings", []):
            print(f"warning: {w}")
        for line in verdict_lines(res):
            print(line)
        for o in [o for o in res["outliers"] if not o.get("gross")][:10]:
            print(f"outlier: collection {o['collection']} sensor {o['sensor']}: normalised RMS "
                  f"{o['normalised_rms']:.1f} ({o['n_above_3sigma']} of {o['n_residuals']} residuals beyond 3 sigma)")
    print(f"{res['status']}: {res['message']} ({time.monotonic() - t0:.2f} s)",
          file=sys.stdout if code == 0 else sys.stderr)
    try:
        _write_results(args.results_file, res)
    except OSError as exc:
        print(f"calibrate: {exc}", file=sys.stderr)
        code = code or 1
    if view is not None:
        view.finish()  # the final estimate stays on /tf for 2 s more, after the results are written
    return code


if __name__ == "__main__":
    sys.exit(main())
