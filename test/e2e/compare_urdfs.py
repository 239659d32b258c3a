#!/usr/bin/env python3
"""Error of each sensor's atomic joint of one URDF against another (the e2e panel test's judge).

    compare_urdfs.py CONFIG ESTIMATED_URDF REFERENCE_URDF

CONFIG gives the sensors and their atomic joints (``parent_link -> child_link``). Prints ONE JSON
object: ``{"<sensor>": {"joint": NAME, "modality": M, "translation_mm": t, "rotation_deg": r}}``
with ``atom_rviz_calibration.geometry.transform_error`` semantics (error of
``inv(T_reference) @ T_estimated``). Exit code 2 and ``{"error": MESSAGE}`` on any problem.
"""
import json
import math
import sys

from atom_rviz_calibration.config import load_config
from atom_rviz_calibration.geometry import Robot, transform_error


def compare(config_path, estimated_path, reference_path):
    """dict: sensor -> joint, modality, translation error (mm), rotation error (deg)."""
    cfg = load_config(config_path)
    if cfg.problems:
        raise ValueError(f"{config_path}: " + "; ".join(f"{p.key}: {p.message}" for p in cfg.problems))
    est, ref = Robot.from_file(estimated_path), Robot.from_file(reference_path)
    out = {}
    for name, s in cfg.data["sensors"].items():
        je = est.joint_between(s["parent_link"], s["child_link"])
        jr = ref.joint_between(s["parent_link"], s["child_link"])
        t, r = transform_error(je.origin, jr.origin)
        out[name] = {"joint": je.name, "modality": s["modality"], "translation_mm": t * 1000.0,
                     "rotation_deg": math.degrees(r)}
    return out


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 3:
        print(json.dumps({"error": "usage: compare_urdfs.py CONFIG ESTIMATED_URDF REFERENCE_URDF"}))
        return 2
    try:
        print(json.dumps(compare(*argv)))
    except Exception as exc:  # the C++ test shows the reason
        print(json.dumps({"error": f"{type(exc).__name__}: {exc}"}))
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
