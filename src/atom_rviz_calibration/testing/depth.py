"""A depth camera added to the synthetic robot of :mod:`.synthetic` (for tests and benchmarks).

``depth_camera`` sits on the tripod beside the world camera (``tripod_top -> depth_camera_link``,
atomic; ``depth_camera_link -> depth_optical``, the optical rotation). Its images are rendered
from the true pose: per pixel the depth ``z`` (m) of the board plane where the ray hits the
board, with Gaussian depth noise ``noise_at_1m * z^2`` (as structured-light and ToF cameras), no
return (0) elsewhere; stored as uint16 millimetres or float32 metres. Labels are ATOM's for a
depth image: ``idxs`` are row-major pixel indices (``v * width + u``) of the board (every
``stride``-th pixel along both axes), ``idxs_limit_points`` the board region's border pixels.
Pure numpy.
"""
import numpy as np

from ..geometry import Pattern, invert, perturb, trans_quat_from_matrix, transform
from . import synthetic as sy

NAME = "depth_camera"
NOMINAL = transform(t=[0.0, 0.1, 0.1])
WIDTH, HEIGHT, F = 160, 120, 150.0


def depth_info(width=WIDTH, height=HEIGHT, f=F):
    """The depth camera's ``camera_info`` (pinhole, no distortion)."""
    return dict(sy.INFO, D=[0.0] * 5, height=height, width=width,
                K=[f, 0, (width - 1) / 2, 0, f, (height - 1) / 2, 0, 0, 1],
                P=[f, 0, (width - 1) / 2, 0, 0, f, (height - 1) / 2, 0, 0, 0, 1, 0])


def render(T_cam_board, pattern, info, noise_at_1m, rng):
    """Depth image (h, w) in metres (0 = no return) and the board mask (h, w) of a board pose."""
    K = np.array(info["K"]).reshape(3, 3)
    h, w = info["height"], info["width"]
    v, u = np.indices((h, w))
    rays = np.column_stack([(u.ravel() - K[0, 2]) / K[0, 0], (v.ravel() - K[1, 2]) / K[1, 1], np.ones(u.size)])
    n, d = T_cam_board[:3, 2], T_cam_board[:3, 2] @ T_cam_board[:3, 3]
    den = rays @ n
    z = np.where(np.abs(den) > 1e-9, d / np.where(np.abs(den) > 1e-9, den, 1.0), -1.0)
    X = (rays * z[:, None] - T_cam_board[:3, 3]) @ T_cam_board[:3, :3]
    on = (z > 0.1) & pattern.contains(X[:, :2])
    z = z + rng.normal(0.0, 1.0, z.shape) * noise_at_1m * z ** 2
    return np.where(on, z, 0.0).reshape(h, w), on.reshape(h, w)


def labels(mask, stride=3):
    """ATOM's depth label of a board mask: ``detected``, ``idxs`` (row-major pixel indices, every
    ``stride``-th pixel along both axes) and ``idxs_limit_points`` (the region's border pixels)."""
    inner = np.zeros_like(mask)
    inner[1:-1, 1:-1] = mask[1:-1, 1:-1] & mask[:-2, 1:-1] & mask[2:, 1:-1] & mask[1:-1, :-2] & mask[1:-1, 2:]
    border = mask & ~inner
    grid = np.zeros_like(mask)
    grid[::stride, ::stride] = True
    board = mask & grid & ~border
    return {"detected": bool(mask.sum() >= 20), "idxs": np.flatnonzero(board.ravel()).tolist(),
            "idxs_limit_points": np.flatnonzero(border.ravel()).tolist()}


def add_depth_camera(ds, truth, seed=0, noise_at_1m=0.002, offset=(0.03, 0.05), encoding="uint16", stride=3):
    """Add ``depth_camera`` to a :func:`.synthetic.make_synthetic` dataset (in place).

    Returns
    -------
    images : dict {collection: ndarray (h, w)}
        uint16 mm or float32 m depth images (the side files' content).
    T_true : ndarray (4, 4)
        The true atomic transform (also put in ``truth["sensors"]``).
    """
    rng = np.random.default_rng([seed, 17])
    true = perturb(NOMINAL, offset[0], offset[1], rng)
    truth["sensors"][NAME] = true
    info = depth_info()
    pattern = Pattern(ds["calibration_config"]["calibration_patterns"]["pattern_1"])
    T_tripod = transform(t=[0.0, 0.0, 1.2])
    images = {}
    for i, (c, col) in enumerate(sorted(ds["collections"].items())):
        T_cam_b = invert(T_tripod @ true @ transform(sy.OPTICAL)) @ truth["pattern"][i]
        z, mask = render(T_cam_b, pattern, info, noise_at_1m, rng)
        images[c] = np.round(z * 1000).astype(np.uint16) if encoding == "uint16" else z.astype(np.float32)
        col["labels"]["pattern_1"][NAME] = labels(mask, stride)
        col["data"][NAME] = {"header": {"stamp": {"secs": i, "nsecs": 0}, "frame_id": "depth_optical"},
                             "data_file": f"{NAME}_{c}.{'png' if encoding == 'uint16' else 'tiff'}",
                             "height": info["height"], "width": info["width"],
                             "encoding": "16UC1" if encoding == "uint16" else "32FC1"}
        for key, T, parent, child in (("tripod_top-depth_camera_link", NOMINAL, "tripod_top", "depth_camera_link"),
                                      ("depth_camera_link-depth_optical", transform(sy.OPTICAL), "depth_camera_link",
                                       "depth_optical")):
            t, q = trans_quat_from_matrix(T)
            col["transforms"][key] = {"trans": t.tolist(), "quat": q.tolist(), "parent": parent, "child": child}
    chain = ["world-base_link", "base_link-tripod_top", "tripod_top-depth_camera_link",
             "depth_camera_link-depth_optical"]
    ds["sensors"][NAME] = {"_name": NAME, "modality": "depth", "parent": "depth_optical", "msg_type": "Image",
                           "calibration_parent": "tripod_top", "calibration_child": "depth_camera_link",
                           "topic": "/depth_camera/depth/image_raw", "camera_info": info,
                           "chain": [{"key": k, "parent": k.split("-")[0], "child": k.split("-")[1]} for k in chain]}
    return images, true
