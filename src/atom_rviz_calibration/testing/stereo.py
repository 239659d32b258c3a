"""A two-camera dataset from OpenCV's sample stereo photographs (``test/data/opencv_stereo``).

Corners come straight from OpenCV (findChessboardCorners + cornerSubPix, the 9x6 board, 25 mm
squares); each camera's intrinsics from ``cv2.calibrateCamera`` on its own views. ``left_camera``
is anchored; ``right_camera``'s atomic transform (left_camera_link -> right_camera_link) starts at
the identity plus a nominal 6 cm baseline. ``flip`` lists views whose right-camera corner ids are
reversed (what a 180-degree chessboard ambiguity produces). For tests and benchmarks of the
optimiser on real photographs; the collection path has its own test.
"""
import glob
import os

import numpy as np

from ..dataset import sensor_entry
from ..geometry import trans_quat_from_matrix, transform

BOARD = (9, 6)
SQUARE = 0.025
DATA = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))),
                    "test", "data", "opencv_stereo")
PATTERN = {"link": "pattern_link", "parent_link": "world", "fixed": False, "pattern_type": "chessboard",
           "dimension": {"x": BOARD[0], "y": BOARD[1]}, "size": SQUARE, "inner_size": None,
           "border_size": {"x": SQUARE, "y": SQUARE}}
OPTICAL = np.array([[0, 0, 1, 0], [-1, 0, 0, 0], [0, -1, 0, 0], [0, 0, 0, 1]], float)  # x fwd link -> optical


def detect(path):
    """(n, 2) sub-pixel corners of the 9x6 board in the image at ``path``, or None."""
    import cv2  # noqa: PLC0415
    img = cv2.imread(path, cv2.IMREAD_GRAYSCALE)
    ok, c = cv2.findChessboardCorners(img, BOARD, cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE)
    if not ok:
        return None
    c = cv2.cornerSubPix(img, c, (11, 11), (-1, -1), (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 30, 0.01))
    return c.reshape(-1, 2).astype(float)


def board_points():
    """(54, 3) corner coordinates in the board frame, OpenCV's order (x fastest), metres."""
    g = np.mgrid[0:BOARD[0], 0:BOARD[1]].T.reshape(-1, 2)
    return np.column_stack([g * SQUARE, np.zeros(len(g))])


def detections(folder=DATA):
    """{view number: (left corners, right corners)} of the pairs detected in both images."""
    out = {}
    for left in sorted(glob.glob(os.path.join(folder, "left*.jpg"))):
        k = os.path.basename(left)[4:-4]
        right = os.path.join(folder, f"right{k}.jpg")
        if not os.path.isfile(right):
            continue
        a, b = detect(left), detect(right)
        if a is not None and b is not None:
            out[k] = (a, b)
    return out


def _camera_info(K, D):
    P = np.column_stack([K, np.zeros(3)])
    return {"height": 480, "width": 640, "distortion_model": "plumb_bob", "D": [float(v) for v in D],
            "K": K.ravel().tolist(), "R": np.eye(3).ravel().tolist(), "P": P.ravel().tolist()}


def _tf(T, parent, child):
    t, q = trans_quat_from_matrix(T)
    return {"trans": t.tolist(), "quat": q.tolist(), "parent": parent, "child": child}


def intrinsics(corners):
    """(K (3, 3), D (5,)) from ``cv2.calibrateCamera`` on the views' corners."""
    import cv2  # noqa: PLC0415
    obj = [board_points().astype(np.float32)] * len(corners)
    img = [c.astype(np.float32).reshape(-1, 1, 2) for c in corners]
    _, K, D, _, _ = cv2.calibrateCamera(obj, img, (640, 480), None, None)
    return K, D.ravel()


def stereo_dataset(flip=(), folder=DATA, views=None):
    """Dataset dict of the detected pairs (keys ``000``...), and the views used (list of numbers).

    Parameters
    ----------
    flip : iterable of str
        View numbers (e.g. ``"12"``) whose right-camera labels are reversed (180-degree flip).
    views : dict or None
        The output of :func:`detections` (computed when None).
    """
    views = detections(folder) if views is None else views
    keys = sorted(views)
    Kl, Dl = intrinsics([views[k][0] for k in keys])
    Kr, Dr = intrinsics([views[k][1] for k in keys])
    n = BOARD[0] * BOARD[1]
    base = transform(t=[0.0, -0.06, 0.0])  # nominal: the right camera 6 cm to the right of the left one
    collections = {}
    for i, k in enumerate(keys):
        left, right = views[k]
        labels = {}
        for name, c in (("left_camera", left), ("right_camera", right)):
            ids = np.arange(n)
            if name == "right_camera" and k in flip:
                ids = ids[::-1]
            labels[name] = {"detected": True,
                            "idxs": sorted(({"id": int(j), "x": float(u), "y": float(v)} for j, (u, v) in zip(ids, c)),
                                           key=lambda p: p["id"])}
        stamp = {"header": {"stamp": {"secs": i, "nsecs": 0}}}
        tfs = {"world-left_camera_link": _tf(np.eye(4), "world", "left_camera_link"),
               "left_camera_link-right_camera_link": _tf(base, "left_camera_link", "right_camera_link"),
               "left_camera_link-left_camera_optical": _tf(OPTICAL, "left_camera_link", "left_camera_optical"),
               "right_camera_link-right_camera_optical": _tf(OPTICAL, "right_camera_link", "right_camera_optical")}
        collections[f"{i:03d}"] = {"data": {s: dict(stamp, height=480, width=640, encoding="mono8") for s in labels},
                                   "labels": {"pattern_1": labels}, "transforms": tfs, "joints": {}}
    sensors = {
        "left_camera": sensor_entry("left_camera", "rgb", "left_camera_optical", "world", "left_camera_link",
                                    "/left/image_raw", [("world", "left_camera_link"),
                                                        ("left_camera_link", "left_camera_optical")],
                                    _camera_info(Kl, Dl)),
        "right_camera": sensor_entry("right_camera", "rgb", "right_camera_optical", "left_camera_link",
                                     "right_camera_link", "/right/image_raw",
                                     [("world", "left_camera_link"), ("left_camera_link", "right_camera_link"),
                                      ("right_camera_link", "right_camera_optical")], _camera_info(Kr, Dr))}
    cfg = {"world_link": "world", "anchored_sensor": "left_camera", "calibration_patterns": {"pattern_1": PATTERN},
           "sensors": {}}
    from ..geometry import Pattern  # noqa: PLC0415
    dataset = {"_metadata": {"version": "3.0"}, "calibration_config": cfg, "sensors": sensors,
               "collections": collections, "patterns": {"pattern_1": Pattern(PATTERN, "pattern_1").to_json()}}
    return dataset, keys
