"""Cross-check of chessboard labels against the current estimate: a label turned by 180 degrees is
corrected when the other cameras outvote it, refused (with the reason) when it cannot be told
which camera is wrong; correct labels pass untouched. Exact projections (no noise): a turned label
is ~180 degrees off, agreeing ones 0."""
import copy

import cv2
import numpy as np

from atom_rviz_calibration import collect as col
from atom_rviz_calibration.collect.orientation import cross_check, turned
from atom_rviz_calibration.demo import robot
from atom_rviz_calibration.demo.sim import DemoSim
from atom_rviz_calibration.geometry import Pattern, matrix_from_rotvec_trans, quat_from_matrix

from test_collector import make_collector, nominal_lookup, observations, STOPS, SENSORS

P = Pattern({"pattern_type": "chessboard", "dimension": {"x": 9, "y": 6}, "size": 0.05, "border_size": 0.05})
K = np.array([[600.0, 0, 320], [0, 600.0, 240], [0, 0, 1]])


def camera_label(T_world_cam, T_world_board):
    T_cb = np.linalg.inv(T_world_cam) @ T_world_board
    rvec = cv2.Rodrigues(T_cb[:3, :3])[0]
    uv, _ = cv2.projectPoints(P.corners, rvec, T_cb[:3, 3], K, np.zeros(5))
    uv = uv.reshape(-1, 2)
    assert np.all((uv > 0) & (uv < [640, 480]))
    return {"detected": True, "idxs": [{"id": i, "x": float(x), "y": float(y)} for i, (x, y) in enumerate(uv)]}


def scene(n_cams):
    """Cameras 1.5 m in front of a board at the world origin (board facing them), a little apart."""
    board = matrix_from_rotvec_trans([0, 0, 0], [-0.2, -0.125, 0])
    cams, transforms, chains = {}, {}, {}
    for k in range(n_cams):
        T = matrix_from_rotvec_trans([0.1 * (k - 1), 0.15 * (k - 1), 0.05 * k], [0.3 * (k - 1), 0.05 * k, -1.5])
        name = f"cam{k}"
        cams[name] = (camera_label(T, board), K, None)
        transforms[f"world-{name}"] = {"trans": T[:3, 3].tolist(), "quat": quat_from_matrix(T[:3, :3]).tolist()}
        chains[name] = [("world", name)]
    return cams, transforms, chains


def turn(cams, name):
    label, k, d = cams[name]
    cams[name] = (dict(label, idxs=turned(label["idxs"], P.n_corners)), k, d)


def test_correct_labels_pass():
    cams, transforms, chains = scene(3)
    assert cross_check(cams, P, transforms, chains) == ([], [], [])


def test_a_turned_label_outvoted_by_the_others_is_turned_back():
    cams, transforms, chains = scene(3)
    truth = copy.deepcopy(cams["cam1"][0])
    turn(cams, "cam1")
    flips, notes, problems = cross_check(cams, P, transforms, chains)
    assert flips == ["cam1"] and problems == []
    assert notes == ["cam1: chessboard label turned by 180 deg to agree with cam0, cam2 (current estimate)"]
    assert turned(cams["cam1"][0]["idxs"], P.n_corners) == truth["idxs"]


def test_two_cameras_that_disagree_are_refused_with_the_reason():
    cams, transforms, chains = scene(2)
    turn(cams, "cam1")
    flips, notes, problems = cross_check(cams, P, transforms, chains)
    assert flips == [] and len(problems) == 1
    assert problems[0].startswith("cam0 and cam1 see the chessboard turned by 1")
    assert "cannot be told" in problems[0]


def test_an_estimate_that_fits_neither_way_is_refused():
    cams, transforms, chains = scene(2)
    T = np.eye(4)
    T[:3, :3] = cv2.Rodrigues(np.array([np.pi / 2, 0, 0]))[0]  # cam1 believed turned by 90 deg
    q = transforms["world-cam1"]
    T[:3, 3] = q["trans"]
    transforms["world-cam1"] = {"trans": q["trans"], "quat": quat_from_matrix(T[:3, :3]).tolist()}
    _, _, problems = cross_check(cams, P, transforms, chains)
    assert problems and "whichever way it is labelled: is the initial estimate right?" in problems[0]


def test_a_single_camera_or_charuco_is_not_checked():
    cams, transforms, chains = scene(1)
    assert cross_check(cams, P, transforms, chains) == ([], [], [])


def _turned_world_camera(tmp_path, third_camera_sees):
    """A demo collection (chessboard, nominal estimate) whose world_camera label is turned by 180
    degrees; rgbd_rgb, the third camera, sees the board or not. (collector, save answer)."""
    sim = DemoSim(0, "chessboard")
    c = make_collector(tmp_path)
    c.patterns = {"pattern_1": sim.pattern}
    stop = next(st for st in STOPS if all(sim.exact_corners(s, st.joints, st.T_world_pattern)[1].all()
                                          for s in robot.CAMERAS))
    for k, t in enumerate((99.8, 99.9, 100.0)):
        for s, obs in observations(stop, t, rng=np.random.default_rng(k)).items():
            if s in robot.CAMERAS:
                obs.payload["image"] = sim.image(s, stop.joints, stop.T_world_pattern, 2.0, np.random.default_rng(k))
            item = c.label(obs)
            lab = item.labels["pattern_1"]
            if s == "world_camera":
                assert lab["detected"], item.extra
                lab["idxs"] = turned(lab["idxs"], sim.pattern.n_corners)
            if s == "rgbd_rgb" and not third_camera_sees:
                lab.update(detected=False, idxs=[])
            c.update(item)
    return c, c.save(nominal_lookup(stop.joints), {})


def test_a_turned_label_is_turned_back_when_two_other_cameras_agree(tmp_path):
    c, (ok, msg) = _turned_world_camera(tmp_path, third_camera_sees=True)
    assert ok, msg
    assert "world_camera: chessboard label turned by 180 deg to agree with hand_camera, rgbd_rgb" in msg
    assert len(c.store) == 1


def test_the_collector_refuses_a_collection_whose_two_cameras_disagree_by_a_turn(tmp_path):
    c, (ok, msg) = _turned_world_camera(tmp_path, third_camera_sees=False)
    assert not ok, msg
    assert "hand_camera and world_camera see the chessboard turned by 1" in msg and "cannot be told" in msg
    assert len(c.store) == 0
    assert col.summary_item("rgb", {"detected": False}, "chessboard orientation ambiguous") == \
        "not detected (chessboard orientation ambiguous)"
    assert set(SENSORS) >= set(robot.CAMERAS)
