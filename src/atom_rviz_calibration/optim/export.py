"""Export a calibration: the URDF/xacro with only the calibrated joints' origins changed, the
dataset with the optimised transforms, and ground truth loading for error reports."""
import copy
import json
import os

import numpy as np

from ..config import resolve_path
from ..dataset import save_dataset
from ..errors import CalibrationError, DatasetError, UrdfError
from ..fileio import atomic_write_text
from ..geometry import Robot, expand_xacro, matrix_from_trans_quat, trans_quat_from_matrix, update_joint_origins_text
from . import camera as cam


def description_candidates(dataset, base_dir=None):
    """The paths ``-ox`` may read the robot description from, in order.

    1. ``calibration_config.description_path``: ``description_file`` as resolved when the dataset
       was collected (relative paths against config.yml's folder, ``package://`` by ROS);
    2. ``description_file`` resolved now (``package://``, ``$VAR``, ``~``; a relative path against
       the dataset folder ``base_dir``, for datasets that do not record the resolved path).
    """
    cfg = dataset.get("calibration_config") or {}
    out = []
    if isinstance(cfg.get("description_path"), str) and cfg["description_path"]:
        out.append(os.path.abspath(os.path.expanduser(cfg["description_path"])))
    text = cfg.get("description_file")
    if isinstance(text, str) and text:
        try:
            path = resolve_path(text, base_dir=base_dir, key="calibration_config.description_file")
        except Exception:  # noqa: BLE001 - unresolvable package:// or $VAR: try it as written
            path = os.path.expanduser(os.path.expandvars(text.replace("file://", "", 1)))
        if path not in out:
            out.append(path)
    return out


def description_path(dataset, base_dir=None):
    """Absolute path of the dataset's robot description (see :func:`description_candidates`), or None."""
    return next((p for p in description_candidates(dataset, base_dir) if os.path.isfile(p)), None)


def calibrated_origins(robot, sensors, state):
    """{joint name: new origin (4, 4)} for every calibrated sensor's atomic joint."""
    out = {}
    for s in sensors:
        j = robot.joint_between(s.cal_parent, s.cal_child)
        if j.type != "fixed":
            raise CalibrationError(f"joint '{j.name}' ({s.cal_parent} -> {s.cal_child}) of sensor '{s.name}' is "
                                   f"{j.type}; only fixed atomic joints can be written")
        out[j.name] = state.A[s.name]
    return out


def write_urdf(dataset, problem, state, out_path, base_dir=None):
    """Write the calibrated description to ``out_path``.

    The dataset's description file text is edited in place (``update_joint_origins_text``)
    when every calibrated joint is written literally in it; otherwise the expanded URDF is
    written with those origins changed.

    Returns
    -------
    str : "edited" or "expanded", how it was produced.

    Raises
    ------
    CalibrationError
        If the dataset names no readable description file (naming the paths tried).
    """
    path = description_path(dataset, base_dir)
    if path is None:
        tried = description_candidates(dataset, base_dir)
        raise CalibrationError("-ox: calibration_config.description_file "
                               f"({(dataset.get('calibration_config') or {}).get('description_file')!r}) "
                               "does not resolve to a readable file"
                               + (f" (tried {', '.join(tried)})" if tried else ""))
    robot = Robot.from_file(path)
    sensors = [s for s in problem.sensors if not s.anchored]
    origins = calibrated_origins(robot, sensors, state)
    with open(path, encoding="utf-8") as f:
        text = f.read()
    try:
        new, how = update_joint_origins_text(text, origins, source=path), "edited"
    except UrdfError:
        expanded = expand_xacro(path) if path.endswith(".xacro") else text
        new, how = update_joint_origins_text(expanded, origins, source=path), "expanded"
    try:
        atomic_write_text(out_path, new)
    except OSError as exc:
        raise CalibrationError(f"-ox: cannot write '{out_path}': {exc}") from exc
    return how


def optimised_dataset(dataset, problem, state):
    """Deep copy of ``dataset`` with the optimised atomic transforms (every collection), pattern
    poses (selected collections, key ``<parent_link>-<link>``) and, if optimised, intrinsics."""
    out = copy.deepcopy(dataset)
    for s in problem.sensors:
        t, q = trans_quat_from_matrix(state.A[s.name])
        for col in out["collections"].values():
            tf = col.setdefault("transforms", {}).setdefault(s.atomic_key,
                                                             {"parent": s.cal_parent, "child": s.cal_child})
            tf["trans"], tf["quat"] = t.tolist(), q.tolist()
        if s.name in problem.layout.intr:
            out["sensors"][s.name]["camera_info"] = cam.apply_to_camera_info(
                out["sensors"][s.name]["camera_info"], s.model, state.K[s.name])
    pcfg = out["calibration_config"]["calibration_patterns"][problem.pattern_name]
    parent, link = pcfg.get("parent_link") or problem.world_link, pcfg.get("link") or problem.pattern_name
    for i, c in enumerate(problem.collections):
        B = state.B[0 if problem.pattern_fixed else i]
        t, q = trans_quat_from_matrix(B)
        out["collections"][c]["transforms"][f"{parent}-{link}"] = {"trans": t.tolist(), "quat": q.tolist(),
                                                                    "parent": parent, "child": link}
    return out


def link_side_files(d, src_folder, dst_folder):
    """Make the side files named by ``d`` available in ``dst_folder`` (hard link, else copy)."""
    import shutil  # noqa: PLC0415
    if os.path.abspath(src_folder) == os.path.abspath(dst_folder):
        return
    for col in d.get("collections", {}).values():
        for entry in (col.get("data") or {}).values():
            name = entry.get("data_file") if isinstance(entry, dict) else None
            src, dst = os.path.join(src_folder, name or ""), os.path.join(dst_folder, name or "")
            if not name or os.path.exists(dst) or not os.path.isfile(src):
                continue
            try:
                os.link(src, dst)
            except OSError:
                shutil.copy2(src, dst)


def write_dataset(d, path, src_folder=None):
    """Write a dataset dict atomically (with the dataset's save_dataset), creating
    the folder and, when it differs from ``src_folder``, linking the side files next to it.

    Raises
    ------
    CalibrationError
        If the folder cannot be created or written (naming it).
    """
    folder = os.path.dirname(os.path.abspath(path))
    try:
        os.makedirs(folder, exist_ok=True)
        if src_folder:
            link_side_files(d, src_folder, folder)
        return save_dataset(d, path)
    except OSError as exc:
        raise CalibrationError(f"-oj: cannot write '{path}': {exc}") from exc


def load_truth(path, dataset):
    """True atomic transforms {sensor: (4, 4)} from a true URDF/xacro or a ground_truth.json.

    ground_truth.json may hold ``{"sensors": {name: {"trans", "quat"} | {"matrix"}}}`` (or the
    sensors mapping at top level).
    """
    if not os.path.isfile(path):
        raise DatasetError(f"ground truth '{path}' does not exist")
    sensors = dataset.get("sensors") or {}
    if path.endswith(".json"):
        with open(path, encoding="utf-8") as f:
            try:
                gt = json.load(f)
            except json.JSONDecodeError as exc:
                raise DatasetError(f"ground truth '{path}': not valid JSON ({exc})") from exc
        table = gt.get("sensors", gt.get("atomic_transforms", gt))
        out = {}
        for name, v in table.items():
            if name not in sensors or not isinstance(v, dict):
                continue
            v = v.get("transform") or v.get("true") or v
            if "matrix" in v:
                out[name] = np.asarray(v["matrix"], dtype=float).reshape(4, 4)
            elif "trans" in v and "quat" in v:
                out[name] = matrix_from_trans_quat(v["trans"], v["quat"])
        if not out:
            raise DatasetError(f"ground truth '{path}': no sensor of the dataset found in it")
        return out
    robot = Robot.from_file(path)
    out = {}
    for name, sd in sensors.items():
        try:
            out[name] = robot.joint_between(sd["calibration_parent"], sd["calibration_child"]).origin
        except (UrdfError, KeyError):
            continue
    return out
