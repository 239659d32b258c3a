"""Cross-check of a collection's chessboard labels: do the cameras agree on the board's orientation?

A chessboard label could be turned by 180 degrees (ids ``k -> n - 1 - k``) if its colours were
misread. With the current estimate of the robot (the collection's transforms: the TF that
set_initial_estimate publishes), every camera that detects the board gives the board's
orientation in the world (``solvePnP``); a turned label shows up as a camera whose board is
turned by about 180 degrees against the others'. Among the ways of turning some labels that make
every pair of cameras agree within :data:`AGREE_DEG`, the one turning the fewest is applied when
it is the only one (a minority of cameras against the rest); when two cameras disagree and which
one is wrong cannot be told, or no way agrees, the collection is refused. Pure Python (numpy +
OpenCV's solvePnP); never imports rospy.
"""
import itertools

import cv2
import numpy as np

from ..geometry import concat, matrix_from_quat, rotation_angle

#: Two cameras agree on the board's orientation when their world orientations differ by less.
AGREE_DEG = 90.0
#: More cameras than this are not cross-checked (2**n ways).
MAX_CAMERAS = 10
_RZ_PI = np.diag([-1.0, -1.0, 1.0])


def turned(idxs, n):
    """A chessboard label's ``idxs`` with every id ``k`` renamed ``n - 1 - k`` (turned by 180 deg)."""
    return sorted(({"id": n - 1 - p["id"], "x": p["x"], "y": p["y"]} for p in idxs), key=lambda p: p["id"])


def chain_matrix(transforms, chain):
    """(4, 4) product of a collection's transforms along ``chain`` [(parent, child), ...]."""
    mats = []
    for parent, child in chain:
        t = transforms[f"{parent}-{child}"]
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = matrix_from_quat(t["quat"]), t["trans"]
        mats.append(T)
    return concat(*mats) if mats else np.eye(4)


def board_rotation(pattern, idxs, K, D):
    """Rotation (3, 3) of the pattern frame in the camera frame from one label, or None."""
    ids = np.array([p["id"] for p in idxs])
    if len(ids) < 4:
        return None
    obj = pattern.corners[ids].astype(np.float64)
    img = np.array([[p["x"], p["y"]] for p in idxs], dtype=np.float64)
    dist = np.zeros(5) if D is None else np.asarray(D, dtype=float)
    ok, rvec, _ = cv2.solvePnP(obj, img, np.asarray(K, dtype=float), dist, flags=cv2.SOLVEPNP_ITERATIVE)
    if not ok:
        return None
    return cv2.Rodrigues(rvec)[0]


def cross_check(cameras, pattern, transforms, chains):
    """Check (and correct) the 180-degree orientation of one pattern's chessboard labels.

    Parameters
    ----------
    cameras : dict
        ``{sensor: (label dict, K (3, 3), D (k,) or None)}`` of the cameras that detect the
        pattern (labels with every corner).
    pattern : geometry.Pattern
        A chessboard.
    transforms : dict
        The collection's transforms (``"parent-child": {trans, quat}``).
    chains : dict
        ``{sensor: [(parent, child), ...]}`` from the world link to each sensor's data frame.

    Returns
    -------
    (turn, notes, problems)
        ``turn``: sensors whose label must be turned; ``notes``: one sentence per correction;
        ``problems``: why the collection must be refused (empty when fine).
    """
    R = {}
    for s, (label, K, D) in cameras.items():
        if K is None or s not in chains:
            continue
        try:
            R_cb = board_rotation(pattern, label["idxs"], K, D)
            T_wc = chain_matrix(transforms, chains[s])
        except (KeyError, cv2.error):
            continue
        if R_cb is not None:
            R[s] = T_wc[:3, :3] @ R_cb
    names = sorted(R)
    if len(names) < 2 or len(names) > MAX_CAMERAS:
        return [], [], []

    def angle(a, b, fa, fb):
        Ra = R[a] @ _RZ_PI if fa else R[a]
        Rb = R[b] @ _RZ_PI if fb else R[b]
        return float(np.rad2deg(rotation_angle(Ra.T @ Rb)))

    pairs = list(itertools.combinations(range(len(names)), 2))
    fits = []
    for flips in itertools.product((False, True), repeat=len(names)):
        if all(angle(names[i], names[j], flips[i], flips[j]) < AGREE_DEG for i, j in pairs):
            fits.append(flips)
    if not fits:
        worst = max(pairs, key=lambda p: angle(names[p[0]], names[p[1]], False, False))
        a, b = names[worst[0]], names[worst[1]]
        return [], [], [f"{a} and {b} see the board turned by {angle(a, b, False, False):.0f} deg against each "
                        "other with the current estimate, whichever way it is labelled: is the initial estimate "
                        "right?"]
    fewest = min(sum(f) for f in fits)
    best = [f for f in fits if sum(f) == fewest]
    if fewest == 0:
        return [], [], []
    if len(best) > 1:
        a, b = names[pairs[0][0]], names[pairs[0][1]]
        bad = [(names[i], names[j]) for i, j in pairs if angle(names[i], names[j], False, False) >= AGREE_DEG]
        a, b = bad[0] if bad else (a, b)
        return [], [], [f"{a} and {b} see the chessboard turned by {angle(a, b, False, False):.0f} deg against each "
                        "other with the current estimate: one label is turned by 180 deg and which one cannot be "
                        "told"]
    turn = [n for n, f in zip(names, best[0]) if f]
    others = [n for n, f in zip(names, best[0]) if not f]
    notes = [f"{s}: chessboard label turned by 180 deg to agree with {', '.join(others)} (current estimate)"
             for s in turn]
    return turn, notes, []
