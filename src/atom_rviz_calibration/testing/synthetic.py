"""A small synthetic calibration problem with known ground truth (for tests and the benchmark).

Robot: ``world -> base_link -> tripod_top`` (static) carrying ``world_camera`` and ``lidar3d``;
``base_link -> ee_link`` (moves every collection) carrying ``hand_camera``; ``base_link ->
lidar2d``. A chessboard faces the sensors 2-3 m away. Cameras see projected corners with
Gaussian pixel noise; LiDARs cast rays (16 rings / one ring) onto the board with range noise.
Returns the dataset dict (docs/dataset.md layout, clouds kept in memory) plus the truth.
"""
import numpy as np

from ..dataset import sensor_entry
from ..dataset.atom_keys import SCAN_INLINE, complete, pattern_entry
from ..geometry import (Pattern, concat, invert, matrix_from_rotvec, matrix_from_rpy, perturb, trans_quat_from_matrix,
                        transform, xyz_rpy_from_matrix)
from ..optim import camera as cam

PATTERN = {"link": "pattern_1", "parent_link": "world", "fixed": False, "pattern_type": "chessboard",
           "dimension": {"x": 9, "y": 7}, "size": 0.1, "inner_size": None, "border_size": {"x": 0.05, "y": 0.05}}
OPTICAL = matrix_from_rpy([-np.pi / 2, 0.0, -np.pi / 2])
INFO = {"height": 480, "width": 640, "distortion_model": "plumb_bob", "D": [-0.05, 0.02, 0.0005, -0.0003, 0.0],
        "K": [600.0, 0, 320.0, 0, 600.0, 240.0, 0, 0, 1], "R": [1, 0, 0, 0, 1, 0, 0, 0, 1],
        "P": [600.0, 0, 320.0, 0, 0, 600.0, 240.0, 0, 0, 0, 1, 0]}
NOMINAL = {  # atomic transforms of the nominal description (the truth differs by a few cm / deg)
    "world_camera": ("tripod_top", "world_camera_link", transform(t=[0.0, 0.0, 0.1])),
    "lidar3d": ("tripod_top", "lidar3d", transform(t=[0.0, 0.0, -0.1])),
    "hand_camera": ("ee_link", "hand_camera_link", transform(t=[0.0, 0.0, 0.05])),
    "lidar2d": ("base_link", "lidar2d", transform(t=[0.2, 0.0, 1.0])),
}
MODALITY = {"world_camera": "rgb", "hand_camera": "rgb", "lidar3d": "lidar3d", "lidar2d": "lidar2d"}


def _tf(T, parent, child):
    t, q = trans_quat_from_matrix(T)
    return {"trans": t.tolist(), "quat": q.tolist(), "parent": parent, "child": child}


def _look_at(eye, target, up_roll, rng):
    """A camera optical frame at ``eye`` looking at ``target`` (z forward), rolled by ``up_roll``."""
    z = target - eye
    z /= np.linalg.norm(z)
    x = np.cross(z, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    R = np.column_stack([x, np.cross(z, x), z]) @ matrix_from_rotvec([0, 0, up_roll])
    return transform(R, eye)


def _scan(T_sensor_pattern, pattern, elevations, az_step, noise, rng):
    """Ray-cast rings onto the board: (board points (n, 3), limit mask (n,)) in the sensor frame."""
    R, t = T_sensor_pattern[:3, :3], T_sensor_pattern[:3, 3]
    n = R[:, 2]
    az = np.arange(-np.pi / 3, np.pi / 3, az_step)
    pts, lim = [], []
    for el in elevations:
        d = np.column_stack([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.full(len(az), np.sin(el))])
        den = d @ n
        rng_t = np.where(np.abs(den) > 1e-9, (n @ t) / np.where(np.abs(den) > 1e-9, den, 1.0), -1.0)
        p = d * rng_t[:, None]
        Xp = (p - t) @ R
        hit = (rng_t > 0) & pattern.contains(Xp[:, :2])
        idx = np.flatnonzero(hit)
        if len(idx) < 3:
            continue
        r = rng_t[idx] + rng.normal(0.0, noise, len(idx))
        pts.append(d[idx] * r[:, None])
        m = np.zeros(len(idx), bool)
        m[[0, -1]] = True
        lim.append(m)
    if not pts:
        return np.zeros((0, 3)), np.zeros(0, bool)
    return np.vstack(pts), np.concatenate(lim)


WALL = dict(PATTERN, link="wall_board", fixed=True)
#: the second pattern (``wall=True``): fixed on the wall, facing the tripod 3.5 m away, up and to the left
T_WALL = transform(matrix_from_rotvec([0.0, 0.0, -0.25]) @ np.column_stack([[0, -1, 0], [0, 0, -1], [1, 0, 0]]).astype(float),
                   [3.5, 1.2, 1.8])


def _camera_label(T_cam_b, pattern, K, D, noise, rng, minimum=4):
    x = pattern.corners @ T_cam_b[:3, :3].T + T_cam_b[:3, 3]
    uv = cv2_project(x, K, D) + rng.normal(0, noise, (len(x), 2))
    ok = (x[:, 2] > 0.1) & (uv[:, 0] >= 0) & (uv[:, 0] < 640) & (uv[:, 1] >= 0) & (uv[:, 1] < 480)
    ids = np.flatnonzero(ok)
    return {"detected": len(ids) >= minimum, "idxs": [{"id": int(j), "x": float(uv[j, 0]), "y": float(uv[j, 1])}
                                                      for j in ids] if len(ids) >= minimum else []}


def make_synthetic(n_collections=20, seed=0, image_noise=0.5, range_noise=0.01, true_offset=(0.03, 0.05),
                   sensors=tuple(NOMINAL), fixed_pattern=False, wall=False):
    """Dataset dict + in-memory clouds + truth.

    With ``wall`` a second pattern ``wall`` (fixed, :data:`T_WALL`) is labelled too, wherever the
    world camera, the hand camera and the 3D LiDAR see it (its points appended to the cloud).

    Returns
    -------
    dataset : dict
        ``sensors``, ``collections`` (with the *nominal* atomic transforms), ``calibration_config``.
    clouds : dict {(collection, sensor): ndarray (n, 3)}
        lidar3d points (stand-ins for the .pcd side files).
    truth : dict
        ``{"sensors": {name: T_true (4, 4)}, "pattern": [T_world_pattern (4, 4) per collection]}``
        (and ``"wall"``: T_world_wall).
    """
    rng = np.random.default_rng(seed)
    pcfg = dict(PATTERN, fixed=fixed_pattern)
    pattern = Pattern(pcfg, "pattern_1")
    centre = np.array([(pattern.extent[0] + pattern.extent[1]) / 2, (pattern.extent[2] + pattern.extent[3]) / 2, 0])
    anchored = "world_camera" if "world_camera" in sensors else None
    true = {s: perturb(NOMINAL[s][2], true_offset[0], true_offset[1], rng) for s in sensors}
    if anchored:  # the anchored sensor is where the description says (it fixes the gauge)
        true[anchored] = NOMINAL[anchored][2].copy()
    K, D = cam.camera_matrix(cam.intrinsics_from_camera_info(INFO)[1]), np.array(INFO["D"])
    T_tripod = transform(t=[0.0, 0.0, 1.2])
    base = {"world-base_link": _tf(np.eye(4), "world", "base_link"),
            "base_link-tripod_top": _tf(T_tripod, "base_link", "tripod_top")}
    fixed_B = None
    collections, clouds, poses = {}, {}, []
    for i in range(n_collections):
        ckey = f"{i:03d}"
        if fixed_B is None or not fixed_pattern:
            c = np.array([rng.uniform(2.0, 3.0), rng.uniform(-0.6, 0.6), rng.uniform(0.9, 1.1)])
            R0 = np.column_stack([[0, -1, 0], [0, 0, -1], [1, 0, 0]]).astype(float)
            R = matrix_from_rotvec(rng.uniform(-0.45, 0.45, 3)) @ R0
            fixed_B = transform(R, c - R @ centre)
        B = fixed_B
        poses.append(B)
        board_c = B[:3, :3] @ centre + B[:3, 3]
        eye = board_c - B[:3, :3] @ np.array([0, 0, rng.uniform(0.9, 1.4)]) + rng.uniform(-0.4, 0.4, 3)
        T_w_hopt = _look_at(eye, board_c + rng.uniform(-0.1, 0.1, 3), rng.uniform(-0.5, 0.5), rng)
        T_w_ee = T_w_hopt @ invert(concat(true.get("hand_camera", np.eye(4)), transform(OPTICAL)))
        tfs = dict(base)
        tfs["base_link-ee_link"] = _tf(T_w_ee, "base_link", "ee_link")
        data, labels, wall_labels = {}, {}, {}
        for s in sensors:
            parent, child, nom = NOMINAL[s]
            tfs[f"{parent}-{child}"] = _tf(nom, parent, child)
            T_w_parent = {"tripod_top": T_tripod, "ee_link": T_w_ee, "base_link": np.eye(4)}[parent]
            stamp = {"header": {"seq": i, "stamp": {"secs": i, "nsecs": 0}, "frame_id": s}}
            if MODALITY[s] == "rgb":
                tfs[f"{child}-{s}_optical"] = _tf(transform(OPTICAL), child, f"{s}_optical")
                T_w_cam = T_w_parent @ true[s] @ transform(OPTICAL)
                lab = _camera_label(invert(T_w_cam) @ B, pattern, K, D, image_noise, rng)
                labels[s] = dict(lab, idxs=lab["idxs"] or [])
                if wall:
                    wall_labels[s] = _camera_label(invert(T_w_cam) @ T_WALL, pattern, K, D, image_noise, rng, minimum=12)
                data[s] = dict(stamp, height=480, width=640, encoding="bgr8", data_file=f"{s}_{ckey}.png")
            else:
                T_s_b = invert(T_w_parent @ true[s]) @ B
                if s == "lidar2d":
                    step = np.deg2rad(0.25)
                    pts, lim = _scan(T_s_b, pattern, [0.0], step, range_noise, rng)
                    ang = np.arctan2(pts[:, 1], pts[:, 0])
                    a0 = -np.pi / 3
                    idx = np.round((ang - a0) / step).astype(int)
                    nbeams = int(np.ceil(2 * np.pi / 3 / step))
                    ranges = [None] * nbeams
                    for j, p in zip(idx, pts):
                        ranges[j] = float(np.linalg.norm(p))
                    a_inc = step
                    data[s] = dict(stamp, angle_min=a0, angle_max=a0 + a_inc * (nbeams - 1), angle_increment=a_inc,
                                   range_min=0.05, range_max=30.0, ranges=ranges, **SCAN_INLINE)
                    labels[s] = {"detected": len(idx) > 0, "idxs": idx.tolist(),
                                 "idxs_limit_points": idx[lim].tolist()}
                else:
                    pts, lim = _scan(T_s_b, pattern, np.deg2rad(np.linspace(-15, 15, 16)), np.deg2rad(0.2),
                                     range_noise, rng)
                    bg = rng.uniform(-5, 5, (50, 3))
                    clouds[(ckey, s)] = np.vstack([bg, pts])
                    idx = np.arange(50, 50 + len(pts))
                    labels[s] = {"detected": len(pts) > 0, "idxs": idx.tolist(), "idxs_limit_points": idx[lim].tolist()}
                    if wall:
                        wp, wl = _scan(invert(T_w_parent @ true[s]) @ T_WALL, pattern, np.deg2rad(np.linspace(-15, 15, 16)),
                                       np.deg2rad(0.2), range_noise, rng)
                        widx = np.arange(len(clouds[(ckey, s)]), len(clouds[(ckey, s)]) + len(wp))
                        clouds[(ckey, s)] = np.vstack([clouds[(ckey, s)], wp])
                        wall_labels[s] = {"detected": len(wp) >= 30, "idxs": widx.tolist() if len(wp) >= 30 else [],
                                          "idxs_limit_points": widx[wl].tolist() if len(wp) >= 30 else []}
                    data[s] = dict(stamp, height=1, width=len(pts) + 50, data_file=f"{s}_{ckey}.pcd")
        collections[ckey] = {"data": data, "labels": {"pattern_1": labels, **({"wall": wall_labels} if wall else {})},
                             "transforms": tfs, "joints": {}}
    sensors_d = {}
    for s in sensors:
        parent, child, _ = NOMINAL[s]
        chain = {"tripod_top": [("world", "base_link"), ("base_link", "tripod_top")],
                 "ee_link": [("world", "base_link"), ("base_link", "ee_link")],
                 "base_link": [("world", "base_link")]}[parent] + [(parent, child)]
        frame = child
        if MODALITY[s] == "rgb":
            chain.append((child, f"{s}_optical"))
            frame = f"{s}_optical"
        sensors_d[s] = sensor_entry(s, MODALITY[s], frame, parent, child, f"/{s}", chain,
                                    dict(INFO) if MODALITY[s] == "rgb" else None)
    cfg = {"world_link": "world", "anchored_sensor": anchored,
           "calibration_patterns": {"pattern_1": pcfg, **({"wall": dict(WALL)} if wall else {})}, "sensors": {}}
    dataset = {"_metadata": {"version": "3.0", "date": "2026-01-01T00:00:00", "user": "synthetic"},
               "calibration_config": cfg, "sensors": sensors_d,
               "collections": collections,
               "patterns": {"pattern_1": pattern_entry(pattern), **({"wall": pattern_entry(pattern)} if wall else {})}}
    return complete(dataset), clouds, dict({"sensors": true, "pattern": poses}, **({"wall": T_WALL} if wall else {}))


def cv2_project(points, K, D):
    import cv2
    uv, _ = cv2.projectPoints(np.ascontiguousarray(points).reshape(-1, 1, 3), np.zeros(3), np.zeros(3), K, D)
    return uv.reshape(-1, 2)


def urdf_text(atomic=None, sensors=tuple(NOMINAL)):
    """A URDF of the synthetic robot with the given atomic transforms (default: the nominal ones).

    ``ee_link`` hangs off ``base_link`` by a floating joint (the arm is not modelled).
    """
    atomic = atomic or {}

    def joint(name, parent, child, T, jtype="fixed"):
        xyz, rpy = xyz_rpy_from_matrix(T)
        return (f'  <joint name="{name}" type="{jtype}">\n    <parent link="{parent}"/>\n    <child link="{child}"/>\n'
                f'    <origin xyz="{" ".join(f"{v:.9g}" for v in xyz)}" rpy="{" ".join(f"{v:.9g}" for v in rpy)}"/>\n'
                '  </joint>\n')
    links = {"world", "base_link", "tripod_top", "ee_link"}
    body = joint("world_to_base", "world", "base_link", np.eye(4))
    body += joint("base_to_tripod", "base_link", "tripod_top", transform(t=[0.0, 0.0, 1.2]))
    body += joint("base_to_ee", "base_link", "ee_link", np.eye(4), "floating")
    for s in sensors:
        parent, child, nom = NOMINAL[s]
        body += joint(f"{child}_joint", parent, child, atomic.get(s, nom))
        links.add(child)
        if MODALITY[s] == "rgb":
            body += joint(f"{s}_optical_joint", child, f"{s}_optical", transform(OPTICAL))
            links.add(f"{s}_optical")
    head = "".join(f'  <link name="{n}"/>\n' for n in sorted(links))
    return f'<?xml version="1.0"?>\n<!-- synthetic test robot -->\n<robot name="synthetic">\n{head}{body}</robot>\n'
