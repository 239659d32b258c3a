"""The fuzzed entry points: each builds its base input once, then answers mutated cases.

``run(name, n, seed, workdir)`` returns a Counter of outcomes and the details of the failures.
"""
import collections
import json
import os
import random
import shutil
import traceback

from fuzzing import (ACCEPTED, BROKEN, DEMO_URDF, REFUSED, TRACEBACK, Broken, _file_bytes, _no_trace, evil,
                     dump_json, dump_yaml_tree, mutate_pcd, mutate_text, mutate_tree, quiet, random_argv,
                     random_changes, random_selection, write_text, yaml_tag_text)

from atom_rviz_calibration.cli import calibrate, config_tool, evaluate, flags
from atom_rviz_calibration.config import load_config
from atom_rviz_calibration.dataset import DatasetStore, load_dataset, select_collections, select_sensors
from atom_rviz_calibration.demo.maker import make_dataset
from atom_rviz_calibration.errors import AtomError
from atom_rviz_calibration.estimate import SensorPoses
from atom_rviz_calibration.geometry import Pattern, load_description

CONFIG = {
    "description_file": DEMO_URDF, "bag_file": "", "world_link": "world", "anchored_sensor": "world_camera",
    "max_duration_between_msgs": 0.5, "package_name": "demo",
    "sensors": {
        "hand_camera": {"link": "hand_camera_optical_frame", "parent_link": "ee_link",
                        "child_link": "hand_camera_link", "topic_name": "/hand_camera/image_raw",
                        "modality": "rgb", "throttle": 5},
        "world_camera": {"link": "world_camera_optical_frame", "parent_link": "tripod_top",
                         "child_link": "world_camera_link", "topic_name": "/world_camera/image_raw",
                         "modality": "rgb"},
        "lidar3d": {"link": "lidar3d", "parent_link": "tripod_top", "child_link": "lidar3d_base_link",
                    "topic_name": "/lidar3d/points", "modality": "lidar3d"},
        "lidar2d": {"link": "lidar2d_link", "parent_link": "base_link", "child_link": "lidar2d_link",
                    "topic_name": "/lidar2d/scan"}},
    "additional_tfs": {"ee": {"parent_link": "base_link", "child_link": "ee_link"}},
    "joints": {},
    "calibration_patterns": {"pattern_1": {
        "link": "pattern_link", "parent_link": "world", "fixed": False, "pattern_type": "charuco",
        "dictionary": "DICT_4X4_100", "mesh_file": "", "border_size": {"x": 0.08, "y": 0.08},
        "dimension": {"x": 11, "y": 8}, "size": 0.06, "inner_size": 0.045}},
}


def _rounded(text):
    return float(f"{float(text):.5g}")


class Base:
    """The inputs every case starts from, built once per work folder."""

    def __init__(self, workdir):
        self.dir = workdir
        os.makedirs(workdir, exist_ok=True)
        self.config = os.path.join(workdir, "config.yml")
        write_text(self.config, dump_yaml_tree(CONFIG))
        self.config_text = open(self.config, encoding="utf-8").read()
        self.demo = os.path.join(workdir, "demo")
        if not os.path.isfile(os.path.join(self.demo, "dataset.json")):
            with quiet():
                make_dataset(self.demo, n_collections=3, seed=3, labels="perfect", pattern_type="chessboard",
                             side_files=False)
        path = os.path.join(self.demo, "dataset.json")
        self.dataset = json.load(open(path), parse_float=_rounded)  # shorter numbers: faster cases
        self.dataset["calibration_config"]["anchored_sensor"] = "world_camera"
        self.calibrated = os.path.join(workdir, "calibrated")
        if not os.path.isfile(os.path.join(self.calibrated, "dataset.json")):
            write_text(path, json.dumps(self.dataset))
            os.makedirs(self.calibrated, exist_ok=True)
            saved, calibrate.make_progress = calibrate.make_progress, lambda args: (lambda rec: None)
            try:
                with quiet():
                    calibrate.main(["-json", path, "-jsf", "none", "-oj", os.path.join(self.calibrated, "dataset.json")])  # 3 collections cannot pin the joints
            finally:
                calibrate.make_progress = saved
        self.calibrated_dataset = json.load(open(os.path.join(self.calibrated, "dataset.json")), parse_float=_rounded)
        self.truth = os.path.join(self.demo, "ground_truth.json")

    def case_dir(self, name):
        """The folder for one case: emptied except for the dataset's side files (linked in once)."""
        folder = os.path.join(self.dir, name)
        os.makedirs(folder, exist_ok=True)
        keep = set()
        for src in (self.demo, self.calibrated):
            for f in os.listdir(src):
                if f.endswith((".pcd", ".png")):  # clouds and depth images (no camera images are written)
                    keep.add(f)
                    dst = os.path.join(folder, f)
                    if os.path.exists(dst) and not os.path.samefile(dst, os.path.join(src, f)):
                        os.unlink(dst)  # a case damaged it: link the good one back
                    if not os.path.exists(dst):
                        os.link(os.path.join(src, f), dst)
        for f in os.listdir(folder):
            if f not in keep:
                path = os.path.join(folder, f)
                shutil.rmtree(path) if os.path.isdir(path) and not os.path.islink(path) else os.unlink(path)
        return folder


def _mutated_config_text(rng, base):
    r = rng.random()
    if r < 0.45:
        return dump_yaml_tree(mutate_tree(rng, CONFIG))
    if r < 0.75:
        return yaml_tag_text(rng, base.config_text)
    return mutate_text(rng, base.config_text)


def _reply_ok(code, reply, codes):
    if code not in codes:
        raise Broken(f"exit code {code}: {reply}")
    text = json.dumps(reply, allow_nan=False)  # what main() prints: must always work
    if code == 3 or "internal error" in text:
        raise AssertionError(f"internal error: {reply}")
    if not reply.get("ok") and not reply.get("error"):
        raise Broken(f"a failure without an error message: {reply}")
    return ACCEPTED if reply.get("ok") else REFUSED


def config_validate(rng, base, folder):
    path = os.path.join(folder, "config.yml")
    write_text(path, _mutated_config_text(rng, base))
    code, reply = config_tool.run(["validate", path])
    outcome = _reply_ok(code, reply, (0, 2))
    return REFUSED if outcome == ACCEPTED and reply["problems"] else outcome


def config_save(rng, base, folder):
    import io
    path = os.path.join(folder, "config.yml")
    write_text(path, base.config_text if rng.random() < 0.7 else _mutated_config_text(rng, base))
    before = _file_bytes(path)
    code, reply = config_tool.run(["save", path], io.StringIO(random_changes(rng)))
    outcome = _reply_ok(code, reply, (0, 1, 2))
    if outcome == REFUSED and _file_bytes(path) != before:
        raise Broken(f"a refused save changed the file: {reply}")
    if outcome == ACCEPTED:
        load_config(path).check()
    return outcome


def _mutated_dataset_text(rng, tree):
    r = rng.random()
    if r < 0.85:
        return dump_json(mutate_tree(rng, tree))
    return mutate_text(rng, json.dumps(tree))


def calibrate_cmd(rng, base, folder):
    path, rf = os.path.join(folder, "dataset.json"), os.path.join(folder, "results.json")
    write_text(path, _mutated_dataset_text(rng, base.dataset) if rng.random() < 0.85 else json.dumps(base.dataset))
    if rng.random() < 0.2:  # a damaged point cloud side file (a new file: never the base's, which is linked)
        pcd = os.path.join(folder, rng.choice(sorted(f for f in os.listdir(folder) if f.endswith(".pcd"))))
        with open(pcd, "rb") as f:
            blob = f.read()
        os.unlink(pcd)
        with open(pcd, "wb") as f:
            f.write(mutate_pcd(rng, blob))
    argv = ["-json", path, "-rf", rf, "-mi", "1"]
    if rng.random() < 0.2:
        argv += rng.choice((["-csf", "0-1"], ["-ssf", "!lidar2d"], ["-uic"], ["-rpd"], ["-oi"], ["-sr", "0.3"],
                            ["-nig", "0.1", "0.1", "-ss", "1"], ["-gt", base.truth], ["-loss", "huber"]))
    saved = calibrate.make_progress
    calibrate.make_progress = lambda args: (lambda rec: None)
    try:
        with quiet() as (out, err):
            code = calibrate.main(argv)
    finally:
        calibrate.make_progress = saved
    _no_trace(out.getvalue(), err.getvalue())
    if code not in (0, 1, 2, 3):  # 4 is an internal error: a bug
        raise AssertionError(f"exit code {code}: {err.getvalue()[-500:]}")
    try:
        res = json.load(open(rf))
    except (OSError, ValueError) as exc:
        raise Broken(f"no readable -rf file ({exc}); stderr: {err.getvalue()[-300:]}")
    if not res.get("status") or not res.get("message"):
        raise Broken(f"-rf lacks status / message: {str(res)[:300]}")
    return REFUSED if code == 2 else ACCEPTED


def evaluate_cmd(rng, base, folder):
    path = os.path.join(folder, "dataset.json")
    write_text(path, _mutated_dataset_text(rng, base.calibrated_dataset))
    argv = ["-json", path]
    if rng.random() < 0.3:
        argv += ["-gt", base.truth]
    if rng.random() < 0.3:
        argv += ["-tc", rng.choice(("0-1", "lambda name: int(name) % 2 == 0", "!0", "3"))]
    with quiet() as (out, err):
        code = evaluate.main(argv)
    _no_trace(out.getvalue(), err.getvalue())
    if code not in (0, 2):
        raise AssertionError(f"exit code {code}")
    if code == 2 and not err.getvalue().startswith("evaluate: "):
        raise Broken(f"refused without a message: {err.getvalue()!r}")
    return REFUSED if code else ACCEPTED


def _sensors_section(dataset):
    return json.loads(json.dumps(dataset["sensors"]))


def store_open(rng, base, folder):
    path = os.path.join(folder, "dataset.json")
    write_text(path, _mutated_dataset_text(rng, base.dataset))
    before = _file_bytes(path)
    try:
        store = DatasetStore(folder, base.dataset["calibration_config"], _sensors_section(base.dataset))
    except AtomError:
        if _file_bytes(path) != before:
            raise Broken("a refused open changed dataset.json")
        return REFUSED
    try:
        store.save()
    except AtomError:
        return REFUSED
    load_dataset(path)
    return ACCEPTED


def _collection_parts(rng, base):
    c = base.dataset["collections"]["000"]
    parts = {"data": c["data"], "labels": c["labels"], "transforms": c["transforms"], "joints": c.get("joints", {})}
    return mutate_tree(rng, parts)


def store_add(rng, base, folder):
    path = os.path.join(folder, "dataset.json")
    write_text(path, json.dumps(base.dataset))
    store = DatasetStore(folder, base.dataset["calibration_config"], _sensors_section(base.dataset))
    before, files = _file_bytes(path), set(os.listdir(folder))
    parts = _collection_parts(rng, base)
    if not isinstance(parts, dict):
        parts = {"data": parts}
    side = None
    if rng.random() < 0.3:
        side = mutate_tree(rng, {"lidar3d_{key}.pcd": {"x": [1.0, 2.0], "y": [0.0, 1.0], "z": [1.0, 1.0]}})
    try:
        store.add_collection(parts.get("data"), parts.get("labels"), parts.get("transforms"), parts.get("joints"),
                             side_files=side)
    except AtomError:
        if _file_bytes(path) != before or set(os.listdir(folder)) != files:
            raise Broken("a refused add changed the dataset folder")
        return REFUSED
    if len(load_dataset(path)["collections"]) != len(base.dataset["collections"]) + 1:
        raise Broken("an accepted add is not in dataset.json")
    return ACCEPTED


def store_delete(rng, base, folder):
    path = os.path.join(folder, "dataset.json")
    tree = base.dataset
    if rng.random() < 0.6:
        tree = json.loads(json.dumps(tree))
        key = rng.choice(sorted(tree["collections"]))
        tree["collections"][key] = mutate_tree(rng, tree["collections"][key])
    write_text(path, dump_json(tree))
    try:
        store = DatasetStore(folder, base.dataset["calibration_config"], _sensors_section(base.dataset))
    except AtomError:
        return REFUSED
    before = _file_bytes(path)
    key = rng.choice(store.keys() or ["000"]) if rng.random() < 0.7 else evil(rng, "001")
    try:
        store.delete_collection(key)
    except AtomError:
        if _file_bytes(path) != before:
            raise Broken("a refused delete rewrote dataset.json")
        return REFUSED
    return ACCEPTED


def selection(rng, base, folder):  # noqa: ARG001
    text = random_selection(rng)
    keys = ["000", "001", "002", "003", "010"]
    sensors = ["hand_camera", "world_camera", "lidar3d", "lidar2d"]
    try:
        chosen = select_collections(text, keys) if rng.random() < 0.5 else select_sensors(text, sensors)
    except AtomError as exc:
        if len(str(exc)) > 2000:
            raise Broken(f"a {len(str(exc))}-character message")
        return REFUSED
    if not chosen or not set(chosen) <= set(keys + sensors):
        raise Broken(f"selected {chosen!r}")
    return ACCEPTED


def node_startup(rng, base, folder):
    """What set_initial_estimate and collect_data do before they touch ROS: the config, the
    description, the patterns, the sensor poses and chains, the dataset store in ~output."""
    path = os.path.join(folder, "config.yml")
    out = os.path.join(folder, "out")
    r = rng.random()
    write_text(path, _mutated_config_text(rng, base) if r < 0.5 else base.config_text)
    if 0.5 <= r < 0.9:  # a good config, a damaged dataset left in ~output
        os.makedirs(out, exist_ok=True)
        write_text(os.path.join(out, "dataset.json"), _mutated_dataset_text(rng, base.dataset))
    elif r >= 0.9:  # ~output is a file, or below one
        write_text(os.path.join(folder, "file"), "a file where the output folder should be")
        out = os.path.join(folder, "file") if rng.random() < 0.5 else os.path.join(folder, "file", "sub")
    try:
        cfg = load_config(path).check().data
        robot, _, _, _ = load_description(cfg)
        patterns = {n: Pattern(p, n) for n, p in cfg["calibration_patterns"].items()}
        for p in patterns.values():
            p.limit_points()
        SensorPoses(robot, cfg["sensors"], cfg.get("anchored_sensor"))
        for s, c in cfg["sensors"].items():
            robot.chain(cfg["world_link"], c["link"])
        DatasetStore(out, cfg, _sensors_section(base.dataset), {n: p.to_json() for n, p in patterns.items()})
    except AtomError:
        return REFUSED
    return ACCEPTED


def flags_parse(rng, base, folder):  # noqa: ARG001
    argv = random_argv(rng, [f.name for f in flags.FLAGS] + [f.long for f in flags.FLAGS]
                       + [u[0] for u in flags.UNSUPPORTED])
    with quiet() as (out, err):
        try:
            flags.parse_args(argv)
        except SystemExit as exc:
            if exc.code == 0:
                return ACCEPTED  # -h / --describe-flags
            lines = err.getvalue().splitlines()
            if exc.code != 2 or len(lines) != 1 or not lines[0].startswith("calibrate: "):
                raise Broken(f"exit {exc.code} with {err.getvalue()!r} for {argv!r}")
            return REFUSED
    return ACCEPTED


ENTRY_POINTS = {"config_tool validate": config_validate, "config_tool save": config_save,
                "calibrate": calibrate_cmd, "evaluate": evaluate_cmd, "DatasetStore open": store_open,
                "DatasetStore add": store_add, "DatasetStore delete": store_delete, "selection": selection,
                "node start-up": node_startup, "calibrate flags": flags_parse}


def run(name, n, seed, workdir, base=None, keep=5):
    """Run ``n`` cases of entry point ``name``; ``(Counter of outcomes, [(case, outcome, detail)])``."""
    base = base or Base(os.path.join(workdir, "base"))
    counts, failures = collections.Counter(), []
    for i in range(n):
        rng = random.Random(f"{name}/{seed}/{i}")
        folder = base.case_dir("case")
        try:
            outcome = ENTRY_POINTS[name](rng, base, folder)
        except Broken as exc:
            outcome, detail = BROKEN, str(exc)
        except (Exception, RecursionError) as exc:  # noqa: BLE001 - that is what we count
            outcome, detail = TRACEBACK, "".join(traceback.format_exception(type(exc), exc, exc.__traceback__))[-3000:]
        else:
            detail = None
        counts[outcome] += 1
        if detail is not None and len(failures) < keep:
            failures.append((i, outcome, detail))
    return counts, failures
