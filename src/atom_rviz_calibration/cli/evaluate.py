"""``rosrun atom_rviz_calibration evaluate -json CALIBRATED_DATASET [-gt TRUTH] [-tc SEL]``.

Prints per-sensor error against ground truth (when given: a true URDF/xacro or the demo's
ground_truth.json), camera-to-camera and LiDAR-to-camera reprojection RMS (px) on the test
collections (``-tc``, through the safe selection parser; default all) and on the rest.
Exit codes: 0 ok, 2 bad input.
"""
import argparse
import json
import os
import sys

from ..dataset import select_collections
from ..errors import AtomError, DatasetError
from ..fileio import atomic_write_bytes
from ..optim import evaluate_calibration, table
from ..optim.camera import CameraModelError
from .loading import read_dataset, read_truth


def build_parser():
    p = argparse.ArgumentParser(prog="evaluate", description="Evaluate a calibrated ATOM dataset.")
    p.add_argument("-json", "--json_file", required=True, help="Calibrated dataset (calibrate -oj output).")
    p.add_argument("-gt", "--ground_truth", default=None, help="True URDF/xacro or ground_truth.json.")
    p.add_argument("-tc", "--test_collections", default=None,
                   help="Test collections, e.g. '20-29' or 'lambda name: int(name) %% 5 == 0' (parsed safely).")
    p.add_argument("-rf", "--results_file", default=None, help="Also write the metrics as JSON here.")
    return p


def _fmt(v, nd=3):
    return "-" if v is None else f"{v:.{nd}f}"


def format_report(res):
    lines = []
    if res.get("truth"):
        rows = [("sensor", "err_t mm", "err_r deg")]
        rows += [(s, _fmt(e["translation_mm"]), _fmt(e["rotation_deg"], 4)) for s, e in res["truth"].items()]
        lines += ["Error vs ground truth", table(rows), ""]
    rows = [("kind", "from", "to", "test RMS coord", "RMS point", "n", "train RMS coord", "RMS point", "n")]
    rows += [(p["kind"], p["from"], p["to"], _fmt(p["test_rms_px"]) if p["kind"] == "camera-camera" else "-",
              _fmt(p.get("test_rms_point_px")), str(p["test_n"]),
              _fmt(p["train_rms_px"]) if p["kind"] == "camera-camera" else "-", _fmt(p.get("train_rms_point_px")),
              str(p["train_n"])) for p in res["pairs"]]
    lines += [f"Reprojection, px ({len(res['test'])} test / {len(res['train'])} train collections)", table(rows),
              "RMS coord: per coordinate, sqrt(mean(dx^2, dy^2)); RMS point: per corner (camera-camera: OpenCV's "
              "reprojection error, sqrt(mean(dx^2 + dy^2))) or per LiDAR / depth limit point (its image distance to the "
              "board outline)"]
    return "\n".join(lines)


def run(args):
    """(exit code, metrics dict or {"error": message})."""
    try:
        d, folder, load_data = read_dataset(args.json_file, intrinsics=True)
        if not (d.get("calibration_config") or {}).get("calibration_patterns"):
            raise DatasetError(f"{args.json_file}: calibration_config.calibration_patterns: missing or empty "
                               "(the evaluation needs the pattern's geometry)")
        test = (select_collections(args.test_collections, sorted(d.get("collections") or {}))
                if args.test_collections else None)
        truth = read_truth(args.ground_truth, d) if args.ground_truth else None
        res = evaluate_calibration(d, load_data, truth, test)
    except (AtomError, CameraModelError) as exc:
        return 2, {"error": str(exc)}
    return 0, res


def main(argv=None):
    args = build_parser().parse_args(sys.argv[1:] if argv is None else argv)
    code, res = run(args)
    if code:
        print(f"evaluate: {res['error']}", file=sys.stderr)
        return code
    print(format_report(res))
    if args.results_file:
        try:
            atomic_write_bytes(os.path.abspath(args.results_file), json.dumps(res, indent=1).encode())
        except (OSError, ValueError) as exc:
            print(f"evaluate: -rf: cannot write '{args.results_file}': {exc}", file=sys.stderr)
            return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
