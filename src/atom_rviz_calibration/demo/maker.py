"""Write a demo dataset (ATOM v3, docs/dataset.md) with known ground truth, without ROS.

``make_demo_dataset --collections N --seed S --output DIR`` writes ``DIR/dataset.json`` (side
files: PNG images, binary PCD clouds; scans inline), ``DIR/nominal.urdf``, ``DIR/true.urdf``,
``DIR/ground_truth.json`` and ``DIR/config.yml``. Sensor data is simulated from the TRUE
description; the dataset's transforms are the NOMINAL ones (as a user's TF would publish them)
and never include the pattern. Labels:

- ``detect`` (default): render images / cast rays and run the labelling functions of
  ``atom_rviz_calibration.collect.labelling`` (what collect_data does);
- ``perfect``: no rendering: exact projections of the true corners + Gaussian pixel noise of
  ``image_noise`` px (ChArUco: corners in view, >= 6; chessboard: all or none), and the board's
  exact ray hits (with range noise) as the cloud, every point labelled; the depth camera sees the
  board alone (with its depth noise) and its pixels are labelled from the ray caster's truth.

Depth images (16UC1 millimetres, PNG side files) are always written: their labels index into them.

Same arguments, same bytes. Pure Python; never imports rospy.
"""
import argparse
import json
import os
import sys
import time

import numpy as np

from ..collect.labelling import MIN_CHARUCO_CORNERS, detect_corners, label_cloud, label_scan
from ..collect.labelling import lidar2d as lab2d
from ..collect.labelling import lidar3d as lab3d
from ..collect.labelling import depth as labd
from ..config import PATTERN_TYPES
from ..dataset import ATOM_DEPTH_SCALE, collection_key, depth_png, save_dataset, sensor_entry, write_image, write_pcd
from ..dataset.atom_keys import SCAN_INLINE, complete, joint_record, pattern_entry
from ..fileio import atomic_write_bytes
from . import robot
from .config import CONFIG_FILE, DemoError, demo_config
from .depthcam import DepthRenderer
from .lidar import LIDAR2D
from . import held
from .held import SCENARIOS
from .scenario import scenario as scenario_stops
from .sim import SENSORS, DemoSim
from .truth import ground_truth

DATE = "2026-01-01T00:00:00"  # fixed, so the same seed gives the same bytes
STOP_PERIOD = 5  # seconds between the stamps of consecutive collections


def _header(i, frame):
    return {"seq": i, "stamp": {"secs": 10 + STOP_PERIOD * i, "nsecs": 0}, "frame_id": frame}


def _sensors_entry(sim, cfg):
    out = {}
    for s in SENSORS:
        c = cfg["sensors"][s]
        chain = [(j.parent, j.child) for j in sim.nominal.chain(cfg["world_link"], c["link"])]
        out[s] = sensor_entry(s, c["modality"], c["link"], c["parent_link"], c["child_link"], c["topic_name"], chain,
                              robot.camera_info_dict(s) if s in robot.CAMERAS or s in robot.DEPTH_CAMERAS else None)
    return out


def _ring_limits(rings, azimuth, idxs):
    limits = []
    for r in np.unique(rings[idxs]):
        sel = idxs[rings[idxs] == r]
        limits += [int(sel[np.argmin(azimuth[sel])]), int(sel[np.argmax(azimuth[sel])])]
    return sorted(set(limits))


def _camera(sim, s, i, stop, labels, image_noise, pixel_noise, rng, folder, side_files):
    K, D, w, h = robot.camera_matrix(s)
    data = {"header": _header(i, robot.SENSOR_FRAMES[s][0]), "height": h, "width": w, "encoding": "bgr8",
            "is_bigendian": 0, "step": 3 * w}
    if labels == "detect":
        img = sim.image(s, stop.joints, stop.T_world_pattern, pixel_noise, rng)
        label = detect_corners(img, sim.pattern, K, D)
        if side_files:
            name = f"{s}_{collection_key(i)}.png"
            write_image(folder, name, img)
            data["data_file"] = name
        return data, label
    uv, ok = sim.exact_corners(s, stop.joints, stop.T_world_pattern)
    uv = uv + rng.normal(0.0, image_noise, size=uv.shape)
    ids = np.flatnonzero(ok)
    enough = len(ids) == sim.pattern.n_corners if sim.pattern.type == "chessboard" else len(ids) >= MIN_CHARUCO_CORNERS
    if not enough:
        return data, {"detected": False, "idxs": []}
    return data, {"detected": True, "idxs": [{"id": int(k), "x": float(uv[k, 0]), "y": float(uv[k, 1])} for k in ids]}


def _lidar3d(sim, i, stop, labels, range_noise, rng):
    """``(data, label, fields)``: the cloud's fields (x y z intensity ring) are for its PCD file."""
    cloud = sim.cloud(stop.joints, stop.T_world_pattern, range_noise, rng, board_only=labels == "perfect")
    pts = cloud["points"]
    data = {"header": _header(i, "lidar3d"), "height": 1, "width": int(len(pts)),
            "fields": ["x", "y", "z", "intensity", "ring"], "is_dense": True,
            "data_file": f"lidar3d_{collection_key(i)}.pcd"}
    fields = {"x": pts[:, 0], "y": pts[:, 1], "z": pts[:, 2], "intensity": cloud["intensity"], "ring": cloud["ring"]}
    if labels == "detect":
        seed = sim.board_centre("lidar3d", stop.joints, stop.T_world_pattern) + rng.normal(0, 0.05, 3)
        lab = label_cloud(pts, cloud["ring"], seed, sim.pattern)
        label = {k: lab[k] for k in ("detected", "idxs", "idxs_limit_points")}
    else:
        idxs = np.arange(len(pts))  # the same acceptance rules as the labeller
        ok = len(idxs) >= lab3d.MIN_POINTS and len(np.unique(cloud["ring"])) >= lab3d.MIN_RINGS
        az = np.arctan2(pts[:, 1], pts[:, 0])
        if ok:
            az = (az - np.arctan2(pts[:, 1].mean(), pts[:, 0].mean()) + np.pi) % (2 * np.pi) - np.pi
        label = {"detected": bool(ok), "idxs": [int(v) for v in idxs] if ok else [],
                 "idxs_limit_points": _ring_limits(cloud["ring"], az, idxs) if ok else []}
    return data, label, fields


def _depth(sim, s, i, stop, labels, depth_noise, rng):
    """``(data, label, image)``: the uint16 millimetre image is for its PNG side file."""
    K, _, w, h = robot.camera_matrix(s)
    z, on_board = sim.depth(s, stop.joints, stop.T_world_pattern, board_only=labels == "perfect")
    img = DepthRenderer.noisy_mm(z, depth_noise, rng)
    data = {"header": _header(i, robot.SENSOR_FRAMES[s][0]), "height": h, "width": w, "encoding": "16UC1",
            "is_bigendian": 0, "step": 2 * w, "depth_scale": ATOM_DEPTH_SCALE,
            "data_file": f"{s}_{collection_key(i)}.png"}
    if labels == "detect":
        seed = sim.board_centre(s, stop.joints, stop.T_world_pattern) + rng.normal(0, 0.05, 3)
        lab = labd.label_depth(img, K, seed, sim.pattern)
        return data, {k: lab[k] for k in ("detected", "idxs", "idxs_limit_points")}, img
    on_board &= img > 0
    if on_board.sum() < labd.MIN_POINTS:  # the same acceptance rule as the labeller
        return data, {"detected": False, "idxs": [], "idxs_limit_points": []}, img
    idxs, limits = labd.labels_from_mask(on_board)
    return data, {"detected": True, "idxs": [int(v) for v in idxs], "idxs_limit_points": [int(v) for v in limits]}, img


def _lidar2d(sim, i, stop, labels, range_noise, rng):
    scan = sim.scan(stop.joints, stop.T_world_pattern, range_noise, rng)
    ranges = scan["ranges"].astype(float)
    no_return = LIDAR2D["range_max"] + 1.0  # JSON has no inf: beyond range_max means no return
    data = {"header": _header(i, "lidar2d_link"), "angle_min": LIDAR2D["angle_min"],
            "angle_max": LIDAR2D["angle_max"], "angle_increment": LIDAR2D["angle_increment"],
            "time_increment": 0.0, "scan_time": 0.1, "range_min": LIDAR2D["range_min"],
            "range_max": LIDAR2D["range_max"],
            "ranges": [round(float(r), 6) if np.isfinite(r) else no_return for r in ranges], "intensities": [],
            **SCAN_INLINE}
    if labels == "detect":
        seed = sim.board_centre("lidar2d", stop.joints, stop.T_world_pattern)[:2] + rng.normal(0, 0.05, 2)
        lab = label_scan(ranges, LIDAR2D["angle_min"], LIDAR2D["angle_increment"], seed, sim.pattern,
                         range_max=LIDAR2D["range_max"])
        label = {k: lab[k] for k in ("detected", "idxs", "idxs_limit_points")}
    else:
        idxs = np.flatnonzero(scan["on_board"])
        ok = len(idxs) >= lab2d.MIN_POINTS
        label = {"detected": bool(ok), "idxs": [int(v) for v in idxs] if ok else [],
                 "idxs_limit_points": [int(idxs[0]), int(idxs[-1])] if ok else []}
    return data, label


def collection(sim, i, stop, seed, labels="perfect", image_noise=0.5, range_noise=0.01, pixel_noise=2.0, folder=None,
               side_files=False, sensors=SENSORS, depth_noise=robot.DEPTH_NOISE_AT_1M):
    """One collection of stop ``i``: ``(entry, clouds)``, ``entry`` its dataset.json record (the
    nominal transforms at the recorded joint positions, the labels), ``clouds`` {sensor: fields}
    the 3D LiDAR's cloud (``x y z intensity ring`` arrays, ``file``: its PCD name) and the depth
    camera's image (``depth``: (h, w) uint16 mm, ``file``: its PNG name). Camera images are
    written to ``folder`` only with ``detect`` labels and ``side_files``; ``depth_noise`` is the
    depth camera's noise sigma at 1 m (metres, growing with the square of the depth)."""
    data, labs, clouds = {}, {}, {}
    for k, s in enumerate(SENSORS):
        rng = np.random.default_rng([seed, i, k, 53])
        if s not in sensors:
            continue
        if s in robot.CAMERAS:
            data[s], labs[s] = _camera(sim, s, i, stop, labels, image_noise, pixel_noise, rng, folder, side_files)
        elif s in robot.DEPTH_CAMERAS:
            data[s], labs[s], img = _depth(sim, s, i, stop, labels, depth_noise, rng)
            clouds[s] = {"depth": img, "file": data[s]["data_file"]}
        elif s == "lidar3d":
            data[s], labs[s], clouds[s] = _lidar3d(sim, i, stop, labels, range_noise, rng)
            clouds[s]["file"] = data[s]["data_file"]
        else:
            data[s], labs[s] = _lidar2d(sim, i, stop, labels, range_noise, rng)
    tfs = sim.transforms(stop.joints)
    entry = {"data": data, "labels": {"pattern_1": labs}, "transforms": tfs,
             "joints": {name: joint_record(q, sim.nominal.joints.get(name), tfs) for name, q in stop.joints.items()}}
    return entry, clouds


def _save_json(path, obj):
    atomic_write_bytes(path, (json.dumps(obj, indent=1, sort_keys=False) + "\n").encode("utf-8"))


def make_dataset(output, n_collections, seed=0, labels="detect", image_noise=0.5, range_noise=0.01,
                 pattern_type="charuco", side_files=True, pixel_noise=2.0, progress=None, scenario="board",
                 depth_noise=robot.DEPTH_NOISE_AT_1M):
    """Write a demo dataset folder.

    Parameters
    ----------
    output : str
        Folder (created if missing).
    n_collections : int
    seed : int
        Seeds the true description, the scenario, the scene and every noise source.
    labels : str
        ``"detect"`` or ``"perfect"`` (see the module docstring).
    image_noise : float
        ``perfect`` labels: Gaussian corner noise sigma, pixels.
    range_noise : float
        LiDAR range noise sigma, metres.
    pattern_type : str
        ``"charuco"`` or ``"chessboard"``.
    side_files : bool
        Write camera images (``detect`` only; point clouds are always written because LiDAR
        labels index into them).
    pixel_noise : float
        ``detect`` labels: image intensity noise sigma, grey levels.
    scenario : str
        ``"board"``: the board on its stand, the arm aims the hand camera at it; ``"held"``: the arm
        holds the board on an uncertain mount (an additional transform) and shows it to the
        tripod's sensors (see :mod:`.held`).
    depth_noise : float
        The depth camera's noise sigma at 1 m depth, metres (it grows with the square of the depth).

    Returns
    -------
    dict
        Paths: ``dataset``, ``nominal_urdf``, ``true_urdf``, ``ground_truth``, ``config``.
    """
    if labels not in ("detect", "perfect"):
        raise DemoError(f"labels: expected 'detect' or 'perfect', got {labels!r}")
    if scenario not in SCENARIOS:
        raise DemoError(f"scenario: expected one of {', '.join(SCENARIOS)}, got {scenario!r}")
    cfg = demo_config(pattern_type)  # validates pattern_type before anything is written
    output = os.path.abspath(os.path.expanduser(output))
    os.makedirs(output, exist_ok=True)
    if scenario == "held":
        sim, cfg = held.held_sim(seed, pattern_type), held.held_config(cfg)
        stops = held.held_stops(sim, n_collections, seed)
    else:
        sim = DemoSim(seed, pattern_type)
        stops = scenario_stops(n_collections, seed, sim.pattern)
    dataset, clouds = assemble(sim, stops, cfg, seed, labels, image_noise, range_noise, pixel_noise, output,
                               side_files, progress, depth_noise=depth_noise)
    for per in clouds.values():
        for fields in per.values():
            if "depth" in fields:
                write_image(output, fields["file"], depth_png(fields["depth"]))  # ATOM's tenths of a mm
            else:
                write_pcd(os.path.join(output, fields.pop("file")), fields)
    paths = {"dataset": os.path.join(output, "dataset.json"), "nominal_urdf": os.path.join(output, "nominal.urdf"),
             "true_urdf": os.path.join(output, "true.urdf"), "ground_truth": os.path.join(output, "ground_truth.json"),
             "config": os.path.join(output, "config.yml")}
    save_dataset(dataset, paths["dataset"])
    nominal, true = (held.held_urdfs(seed) if scenario == "held" else (robot.nominal_urdf(), robot.true_urdf(seed)))
    atomic_write_bytes(paths["nominal_urdf"], nominal.encode("utf-8"))
    atomic_write_bytes(paths["true_urdf"], true.encode("utf-8"))
    _save_json(paths["ground_truth"], ground_truth(sim, stops, seed, labels, image_noise, range_noise, pixel_noise,
                                                   held.ADDITIONAL if scenario == "held" else None, depth_noise))
    _copy_config(paths["config"], pattern_type, scenario)
    return paths


def assemble(sim, stops, cfg, seed, labels="perfect", image_noise=0.5, range_noise=0.01, pixel_noise=2.0, folder=None,
             side_files=False, progress=None, depth_noise=robot.DEPTH_NOISE_AT_1M):
    """The dataset dict of ``stops`` and the 3D LiDAR clouds and depth images {collection: {sensor:
    fields}} (see :func:`collection`), in memory."""
    collections, clouds = {}, {}
    for i, stop in enumerate(stops):
        key = collection_key(i)
        collections[key], clouds[key] = collection(sim, i, stop, seed, labels, image_noise, range_noise, pixel_noise,
                                                   folder, side_files, depth_noise=depth_noise)
        if progress:
            progress(i + 1, len(stops))
    dataset = {"_metadata": {"version": "3.0", "date": DATE, "user": "atom_rviz_calibration demo",
                             "generator": "atom_rviz_calibration.demo.maker", "collections_count": len(stops),
                             "package_name": cfg.get("package_name") or "atom_rviz_calibration",
                             "demo": {"seed": seed, "labels": labels}},
               "calibration_config": cfg, "sensors": _sensors_entry(sim, cfg), "collections": collections,
               "patterns": {"pattern_1": pattern_entry(sim.pattern)}}
    return complete(dataset), clouds


def _copy_config(dest, pattern_type, scenario="board"):
    with open(CONFIG_FILE, encoding="utf-8") as f:
        text = f.read()
    if pattern_type != "charuco":
        text = text.replace('pattern_type: "charuco"', f'pattern_type: "{pattern_type}"')
    if scenario == "held":
        text = held.held_config_text(text)
    atomic_write_bytes(dest, text.encode("utf-8"))


def main(argv=None):
    """Command line: ``make_demo_dataset --collections N --seed S --output DIR [...]``."""
    ap = argparse.ArgumentParser(prog="make_demo_dataset", description=__doc__.split("\n\n")[0])
    ap.add_argument("--collections", "-n", type=int, default=30, help="number of collections (default 30)")
    ap.add_argument("--seed", "-s", type=int, default=0, help="seed of everything (default 0)")
    ap.add_argument("--output", "-o", required=True, help="output folder")
    ap.add_argument("--labels", choices=("detect", "perfect"), default="detect",
                    help="detect: render and label (default); perfect: exact labels + noise, no rendering")
    ap.add_argument("--image-noise", type=float, default=0.5, help="perfect labels: corner noise sigma, px")
    ap.add_argument("--pixel-noise", type=float, default=2.0, help="detect labels: intensity noise sigma, grey levels")
    ap.add_argument("--range-noise", type=float, default=0.01, help="LiDAR range noise sigma, m (default 0.01)")
    ap.add_argument("--depth-noise", type=float, default=robot.DEPTH_NOISE_AT_1M,
                    help="depth camera noise sigma at 1 m, m (grows with the square of the depth; default "
                         f"{robot.DEPTH_NOISE_AT_1M})")
    ap.add_argument("--pattern", choices=PATTERN_TYPES, default="charuco")
    ap.add_argument("--no-side-files", action="store_true", help="do not write camera images")
    ap.add_argument("--scenario", choices=SCENARIOS, default="board",
                    help="board: the board on a stand (default); held: the arm holds it on an uncertain mount")
    args = ap.parse_args(argv)
    if args.collections < 1:
        ap.error("--collections must be >= 1")
    if not args.depth_noise >= 0:
        ap.error("--depth-noise must be >= 0")
    t0 = time.monotonic()

    def progress(k, n):
        if k == n or k % max(n // 10, 1) == 0:
            print(f"collection {k}/{n}", file=sys.stderr, flush=True)

    paths = make_dataset(args.output, args.collections, args.seed, args.labels, args.image_noise, args.range_noise,
                         args.pattern, not args.no_side_files, args.pixel_noise, progress=progress,
                         scenario=args.scenario, depth_noise=args.depth_noise)
    for key, path in paths.items():
        print(f"{key}: {path}")
    print(f"time: {time.monotonic() - t0:.2f} s")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
