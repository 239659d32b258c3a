"""``rosrun atom_rviz_calibration calibrate -json DATASET [flags]``: the calibrate command.

The flags of ATOM's calibrate (defined once, in :mod:`.cli.flags`) plus a few newer ones. Selections
(``-ssf`` / ``-csf``) go through the safe selection parser, never ``eval``. Progress is published
latched on ``/calibrate/progress`` when a ROS master is up (rospy is imported lazily, only here),
printed otherwise. SIGINT / SIGTERM stop the solver; the best iterate is still written.
Exit codes: 0 converged, 1 solve failed / unobservable, 2 bad input, 130 stopped.
"""
import argparse
import json
import os
import signal
import sys
import time


from .cli import flags
from .optim import Options, build_problem, initial_state, solve
from .optim import report
from .optim.covariance import covariance, transform_sigmas
from .optim.errors import AtomError, CalibrationError, DatasetError, UnobservableError
from .optim.export import load_truth, optimised_dataset, write_dataset, write_urdf
from .optim.residuals import evaluate



def build_parser():
    """The calibrate parser (built from the flag definitions in :mod:`.cli.flags`)."""
    return flags.build_parser()


def parse_args(argv):
    """Parsed and checked flags (argparse.Namespace); exits 2 with one line on a bad command line."""
    return flags.parse_args(argv)


def _load(path):
    """(dataset dict, folder, load_data callable) via the data layer."""
    if not os.path.isfile(path):
        raise DatasetError(f"-json: dataset file '{path}' does not exist")
    from . import dataset as dl  # noqa: PLC0415 (data layer; imported when needed)
    d = dl.load_dataset(path)
    folder = os.path.dirname(os.path.abspath(path))

    def load_data(ckey, sensor):
        return dl.load_sensor_data(folder, d, ckey, sensor)
    return d, folder, load_data


def options_from_args(args, dataset):
    """Options from the flags; selections through the safe parser (SelectionError if bad)."""
    from . import selection  # noqa: PLC0415
    sensors = collections = None
    if args.sensor_selection_function:
        sensors = selection.select_sensors(args.sensor_selection_function, list(dataset.get("sensors") or {}))
    if args.collection_selection_function:
        collections = selection.select_collections(args.collection_selection_function,
                                                   sorted(dataset.get("collections") or {}))
    sigma = {"rgb": args.rgb_sigma, "lidar3d": args.lidar_sigma, "lidar2d": args.lidar_sigma, "depth": args.lidar_sigma}
    return Options(sigma=sigma, optimize_intrinsics=args.optimize_intrinsics,
                   use_incomplete_collections=args.use_incomplete_collections,
                   remove_partial_detections=args.remove_partial_detections, sample_residuals=args.sample_residuals,
                   seed=args.sample_seed, noisy_initial_guess=tuple(args.noisy_initial_guess or (0.0, 0.0)),
                   loss=args.loss, f_scale=args.f_scale, max_iterations=args.max_iterations, pattern=args.pattern,
                   lidar_residual=args.lidar_residual,
                   sensors=sensors, collections=collections)


class PrintProgress:
    """Progress to stdout (one line per iteration with -vo, else start and end only)."""

    def __init__(self, every=False, stream=sys.stdout):
        self.every, self.stream, self.header, self.last = every, stream, False, None

    def __call__(self, rec):
        key = (rec["iteration"], rec["status"])
        if not (self.every or rec["status"] != "running") or key == self.last or not rec.get("sensor_rms"):
            return
        self.last = key
        names = list(rec["sensor_rms"])
        if not self.header:
            print("iter  total_error       elapsed  " + "  ".join(f"{n}[{'mm' if rec['units'][n] == 'm' else 'px'}]"
                                                          for n in names) + "  status", file=self.stream)
            self.header = True
        vals = "  ".join(f"{rec['sensor_rms'][n] * (1e3 if rec['units'][n] == 'm' else 1):.4f}".rjust(len(n) + 4)
                         for n in names)
        print(f"{rec['iteration']:4d}  {rec['total_error']:14.6g}  {rec['elapsed']:7.3f}s  {vals}  {rec['status']}",
              file=self.stream, flush=True)


class RosProgress:
    """Publishes OptimizationProgress latched on /calibrate/progress (rospy imported here only)."""

    def __init__(self):
        import rospy  # noqa: PLC0415
        from .msg import OptimizationProgress  # noqa: PLC0415
        self.rospy, self.Msg = rospy, OptimizationProgress
        rospy.init_node("calibrate", anonymous=True, disable_signals=True)
        self.pub = rospy.Publisher("/calibrate/progress", OptimizationProgress, queue_size=10, latch=True)
        self._wait_for_subscribers(2.0)

    def _wait_for_subscribers(self, timeout):
        """Wait (at most ``timeout`` s) until the subscribers the master knows (the panel) are connected.

        A latched topic keeps only its last message: without this, a solve faster than the
        connection handshake (~0.1-1 s) loses its first iterations from the panel's live plots.
        """
        try:
            import rosgraph  # noqa: PLC0415
            subs = rosgraph.Master(self.rospy.get_name()).getSystemState()[1]
        except Exception:  # no answer from the master: publish as before
            return
        wanted = sum(len(nodes) for topic, nodes in subs if topic == "/calibrate/progress")
        deadline = time.monotonic() + timeout
        while self.pub.get_num_connections() < wanted and time.monotonic() < deadline:
            time.sleep(0.02)

    def __call__(self, rec):
        m = self.Msg()
        m.header.stamp = self.rospy.Time.now()
        m.iteration, m.total_error, m.elapsed = int(rec["iteration"]), float(rec["total_error"]), float(rec["elapsed"])
        names = list(rec.get("sensor_rms", {}))
        m.sensor_names = names
        m.sensor_rms = [float(rec["sensor_rms"][n]) for n in names]
        m.sensor_units = [rec["units"][n] for n in names]
        m.status, m.message = rec["status"], rec.get("message", "")
        self.pub.publish(m)
        if m.status in ("converged", "stopped", "failed"):
            self.rospy.sleep(0.3)  # let the last (latched) message reach subscribers before exiting


def make_progress(args):
    """Callables receiving progress records: the printer, plus ROS when a master is up."""
    sinks = [PrintProgress(every=args.view_optimization)]
    try:
        import rosgraph  # noqa: PLC0415
        if rosgraph.is_master_online():
            sinks.append(RosProgress())
    except Exception as exc:  # noqa: BLE001 - no ROS is a normal way to run this command
        if args.verbose:
            print(f"note: not publishing progress on ROS ({exc})")
    return lambda rec: [s(rec) for s in sinks]


def _write_results(path, res):
    if path:
        from .fileio import atomic_write_bytes  # noqa: PLC0415
        atomic_write_bytes(os.path.abspath(path), json.dumps(res, indent=1).encode())


def _final(progress, status, message, it=0, total=0.0, rms=None, units=None, elapsed=0.0):
    progress({"iteration": it, "total_error": total, "sensor_rms": rms or {}, "units": units or {},
              "elapsed": elapsed, "status": status, "message": message})


def run(args, progress=None, stop=None):
    """Run a calibration from parsed flags. Returns ``(exit_code, results dict)``."""
    progress = progress or (lambda rec: None)
    try:
        dataset, folder, load_data = _load(args.json_file)
        options = options_from_args(args, dataset)
        problem = build_problem(dataset, load_data, options)
        truth = load_truth(args.ground_truth, dataset) if args.ground_truth else None
    except AtomError as exc:
        _final(progress, "failed", str(exc))
        return 2, report.failure_dict(str(exc))
    if args.verbose:
        print(f"{len(problem.collections)} collections, sensors {[s.name for s in problem.sensors]}, "
              f"anchored {problem.anchored_sensor}, pattern {problem.pattern_name} "
              f"({'fixed' if problem.pattern_fixed else 'one pose per collection'})")
        for c, why in problem.dropped.items():
            print(f"  removed collection {c}: {why}")
    try:
        result = solve(problem, initial_state(problem), progress=progress, should_stop=stop)
    except (UnobservableError, CalibrationError) as exc:
        _final(progress, "failed", str(exc))
        return 1, report.failure_dict(str(exc))
    cov, sigma2 = covariance(problem, evaluate(problem, result.state, jac=True), options.loss, options.f_scale)
    blocks = evaluate(problem, result.state, moments=False)  # every residual, for the tables
    outputs, code = {}, {"converged": 0, "stopped": 130}.get(result.status, 1)
    try:
        if args.output_xacro:
            how = write_urdf(dataset, problem, result.state, args.output_xacro, base_dir=folder)
            outputs["urdf"] = os.path.abspath(args.output_xacro)
            outputs["urdf_written_as"] = how  # "edited": the description's text; "expanded": the URDF
        if args.output_json:
            write_dataset(optimised_dataset(dataset, problem, result.state), args.output_json, folder)
            outputs["json"] = os.path.abspath(args.output_json)
    except AtomError as exc:
        result.message += f"; export failed: {exc}"
        code = code or 1
    res = report.results_dict(problem, result, blocks, transform_sigmas(problem, cov), truth, outputs,
                              extra={"residual_variance_factor": sigma2})
    last = result.history[-1] if result.history else {}
    if last.get("status") != result.status:  # e.g. stopped: the last record said "running"
        _final(progress, result.status, result.message, result.iterations, last.get("total_error", 0.0),
               last.get("sensor_rms"), last.get("units"), result.elapsed)
    return code, res


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)
    stopped = {"flag": False}

    def on_signal(signum, frame):  # noqa: ARG001
        stopped["flag"] = True
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, on_signal)
    t0 = time.monotonic()
    progress = make_progress(args)
    code, res = run(args, progress=progress, stop=lambda: stopped["flag"])
    if res.get("sensors"):
        print(report.sensor_table(res))
        if args.verbose:
            print(report.collection_table(res))
        for w in res.get("warnings", []):
            print(f"warning: {w}")
        for o in res["outliers"][:10]:
            print(f"outlier: collection {o['collection']} sensor {o['sensor']}: normalised RMS "
                  f"{o['normalised_rms']:.1f} ({o['n_above_3sigma']} of {o['n_residuals']} residuals beyond 3 sigma)")
    print(f"{res['status']}: {res['message']} ({time.monotonic() - t0:.2f} s)",
          file=sys.stdout if code == 0 else sys.stderr)
    _write_results(args.results_file, res)
    return code


if __name__ == "__main__":
    sys.exit(main())
