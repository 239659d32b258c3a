"""The labelled camera image: corner ids, the origin corner and the board axes, or why not detected.

What collect_data publishes on ``/collect_data/<sensor>/labelled``. Pure Python (OpenCV drawing);
never imports rospy.
"""
import cv2
import numpy as np

GREEN, RED, BLUE, YELLOW, WHITE = (0, 200, 0), (0, 0, 255), (255, 80, 0), (0, 255, 255), (255, 255, 255)
#: Board axes drawn this many squares long.
AXIS_SQUARES = 3


def _bgr(image):
    img = np.asarray(image)
    if img.ndim == 2:
        img = cv2.cvtColor(img.astype(np.uint8), cv2.COLOR_GRAY2BGR)
    elif img.dtype != np.uint8:  # depth: not drawn on
        img = cv2.cvtColor(cv2.normalize(img[..., 0] if img.ndim == 3 else img, None, 0, 255,
                                         cv2.NORM_MINMAX).astype(np.uint8), cv2.COLOR_GRAY2BGR)
    return np.ascontiguousarray(img[..., :3]).copy()


def _text(img, text, org, scale, colour, thick=1):
    cv2.putText(img, text, org, cv2.FONT_HERSHEY_SIMPLEX, scale, (0, 0, 0), thick + 2, cv2.LINE_AA)
    cv2.putText(img, text, org, cv2.FONT_HERSHEY_SIMPLEX, scale, colour, thick, cv2.LINE_AA)


def board_axes(pattern, idxs):
    """Image points (3, 2) of the pattern frame's origin and of ``AXIS_SQUARES`` squares along x
    and y, from the homography of the detected corners; None with fewer than 4 corners."""
    if len(idxs) < 4:
        return None
    ids = np.array([p["id"] for p in idxs])
    obj = pattern.corners[ids, :2].astype(np.float64)
    img = np.array([[p["x"], p["y"]] for p in idxs], dtype=np.float64)
    H, _ = cv2.findHomography(obj, img, 0)
    if H is None:
        return None
    L = AXIS_SQUARES * pattern.size
    pts = np.array([[0.0, 0.0], [L, 0.0], [0.0, L]]).reshape(-1, 1, 2)
    return cv2.perspectiveTransform(pts, H).reshape(3, 2)


def draw_detection(image, label, pattern=None, reason=""):
    """A bgr8 copy of ``image`` with the label drawn.

    Parameters
    ----------
    image : ndarray, shape (h, w) or (h, w, 3)
    label : dict
        ``detected`` and ``idxs`` ``[{"id", "x", "y"}]`` (pixels).
    pattern : geometry.Pattern, optional
        Needed for the axes (x red, y green, from the origin corner, id 0's position).
    reason : str
        Why the pattern was not detected, printed under "pattern not detected".

    Returns
    -------
    ndarray, shape (h, w, 3), uint8
    """
    img = _bgr(image)
    h, w = img.shape[:2]
    scale = max(0.3, w / 2000.0)
    if not label.get("detected"):
        _text(img, "pattern not detected", (10, int(30 * scale / 0.32)), 2.5 * scale, RED, 2)
        if reason:
            _text(img, reason[:90], (10, int(60 * scale / 0.32)), 1.3 * scale, RED, 1)
        return img
    r = max(2, int(round(w / 320)))
    for p in label["idxs"]:
        c = (int(round(p["x"])), int(round(p["y"])))
        cv2.circle(img, c, r, GREEN, 1, cv2.LINE_AA)
        _text(img, str(p["id"]), (c[0] + r + 1, c[1] - r - 1), scale, YELLOW)
    if pattern is not None:
        axes = board_axes(pattern, label["idxs"])
        if axes is not None and np.all(np.isfinite(axes)):
            o, x, y = (tuple(int(round(v)) for v in q) for q in axes)
            cv2.arrowedLine(img, o, x, RED, max(2, r // 2), cv2.LINE_AA, tipLength=0.15)
            cv2.arrowedLine(img, o, y, GREEN, max(2, r // 2), cv2.LINE_AA, tipLength=0.15)
            _text(img, "x", x, 1.6 * scale, RED, 2)
            _text(img, "y", y, 1.6 * scale, GREEN, 2)
    origin = [p for p in label["idxs"] if p["id"] == 0]
    if origin:
        c = (int(round(origin[0]["x"])), int(round(origin[0]["y"])))
        cv2.circle(img, c, 3 * r, BLUE, 2, cv2.LINE_AA)
        _text(img, "origin (id 0)", (c[0] + 3 * r + 2, c[1] + 3 * r + 12), 1.3 * scale, WHITE)
    return img
