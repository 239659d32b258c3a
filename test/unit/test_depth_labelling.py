"""Depth-image labelling (collect.labelling.depth): the board in the demo's RGB-D depth images
(rendered from the true robot with 2 mm at 1 m of noise growing with depth^2), the board absent,
and each rejection rule on a scene built for it.

Tolerances: every labelled pixel is a true board pixel; >= 95 % of the limit pixels lie on the
true board's border (within one pixel); the new seed within 1 cm of the true board pixels'
centroid."""
import numpy as np
import pytest

from atom_rviz_calibration.collect.labelling import LabellingError, label_depth
from atom_rviz_calibration.collect.labelling.depth import MIN_POINTS, labels_from_mask
from atom_rviz_calibration.demo import robot
from atom_rviz_calibration.demo.depthcam import DepthRenderer
from atom_rviz_calibration.demo.scenario import scenario
from atom_rviz_calibration.demo.sim import DemoSim
from atom_rviz_calibration.geometry import invert

SIM = DemoSim(0)
STOPS = scenario(8, 0, SIM.pattern)
K, _, W, H = robot.camera_matrix("rgbd_depth")
V, U = np.indices((H, W))
RAYS = np.dstack([(U - K[0, 2]) / K[0, 0], (V - K[1, 2]) / K[1, 1], np.ones((H, W))])


def demo_view(k, noise=robot.DEPTH_NOISE_AT_1M, seed=0):
    """(uint16 mm image, true board mask, true board centre, true plane normal) of stop ``k``."""
    st = STOPS[k]
    z, mask = SIM.depth("rgbd_depth", st.joints, st.T_world_pattern)
    img = DepthRenderer.noisy_mm(z, noise, np.random.default_rng([seed, k]))
    T = invert(SIM.sensor_pose("rgbd_depth", st.joints)) @ st.T_world_pattern
    return img, mask & (img > 0), SIM.board_centre("rgbd_depth", st.joints, st.T_world_pattern), T[:3, 2]


def plane_depth(normal, point):
    """Depth (h, w) metres of the plane through ``point`` with ``normal`` (NaN where behind)."""
    normal = np.asarray(normal, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        z = (normal @ np.asarray(point, dtype=float)) / (RAYS @ normal)
    return np.where(z > 0, z, np.nan)


def to_mm(z):
    return np.round(np.nan_to_num(z, nan=0.0) * 1000).astype(np.uint16)


def border(mask):
    """True board border pixels (a 4-neighbour outside the mask)."""
    out = np.zeros_like(mask)
    pad = np.pad(mask, 1)
    out |= mask & ~(pad[:-2, 1:-1] & pad[2:, 1:-1] & pad[1:-1, :-2] & pad[1:-1, 2:])
    return out


@pytest.mark.parametrize("k", [0, 1, 2, 3])
def test_board_found_in_the_demo_scene(k):
    img, truth, centre, normal = demo_view(k)
    r = label_depth(img, K, centre + np.array([0.08, -0.05, 0.1]), SIM.pattern)
    assert r["detected"] and r["reason"] == ""
    idxs, lim = np.array(r["idxs"]), np.array(r["idxs_limit_points"])
    assert truth.ravel()[idxs].all()                       # no pixel off the board
    assert len(idxs) > 0.9 * truth.sum() / 16              # about every 4th pixel of each axis
    assert set(lim) <= set(idxs) and len(lim) > 100
    near_border = np.zeros_like(truth)
    b = border(truth)
    near_border[1:-1, 1:-1] = b[1:-1, 1:-1] | b[:-2, 1:-1] | b[2:, 1:-1] | b[1:-1, :-2] | b[1:-1, 2:]
    assert near_border.ravel()[lim].mean() >= 0.95
    pts = (RAYS * img[..., None] / 1000.0)[truth]  # the board's pixels weigh its nearer side more
    assert np.linalg.norm(np.array(r["centre"]) - pts.mean(axis=0)) < 0.01
    assert np.linalg.norm(np.array(r["centre"]) - centre) < 0.06
    assert abs(abs(np.dot(r["plane"][:3], normal)) - 1) < 1 - np.cos(np.deg2rad(1.0))


def test_float_metres_give_the_same_labels_as_millimetres():
    img, _, centre, _ = demo_view(0)
    a = label_depth(img, K, centre, SIM.pattern)
    b = label_depth(img.astype(np.float32) / 1000.0, K, centre, SIM.pattern)
    assert a["detected"] and a["idxs"] == b["idxs"] and a["idxs_limit_points"] == b["idxs_limit_points"]


def test_board_absent_is_not_detected():
    """The same scene with the board taken away: the seed is in front of the floor and the room."""
    st = STOPS[0]
    away = st.T_world_pattern.copy()
    away[:3, 3] += [0.0, 0.0, 50.0]
    z, mask = SIM.depth("rgbd_depth", st.joints, away)
    assert not mask.any()
    centre = SIM.board_centre("rgbd_depth", st.joints, st.T_world_pattern)
    for seed in (centre, centre + [0.0, 0.3, 0.0]):
        r = label_depth(DepthRenderer.noisy_mm(z, 0.002, np.random.default_rng(1)), K, seed, SIM.pattern)
        assert not r["detected"] and r["idxs"] == [] and r["idxs_limit_points"] == [] and r["reason"]


def test_seed_off_the_board():
    img, _, centre, _ = demo_view(0)
    r = label_depth(img, K, [0.0, 0.0, 0.5], SIM.pattern)  # nothing within 0.6 m of it
    assert not r["detected"] and r["reason"].startswith("seed off the board (no depth")
    r = label_depth(img, K, [0.0, 0.0, -2.0], SIM.pattern)
    assert not r["detected"] and "behind the camera" in r["reason"]
    r = label_depth(img, K, [np.nan, 0.0, 2.0], SIM.pattern)
    assert not r["detected"] and r["reason"] == "seed is not a 3D point"


def test_too_few_points():
    z = np.full((H, W), np.nan)
    z[100:109, 150:159] = 1.5  # a 9 x 9 patch, nothing else returns
    r = label_depth(to_mm(z), K, [0.0, 0.0, 1.5], SIM.pattern)
    assert not r["detected"] and r["reason"] == f"too few points (81 board pixels, at least {MIN_POINTS})"


def test_plane_residual_too_large():
    """A ball of 0.5 m radius where the board should be: smooth and connected, but not flat."""
    c, rad = np.array([0.0, 0.0, 1.8]), 0.5
    b = RAYS @ c / np.sum(RAYS ** 2, axis=2)
    disc = b ** 2 - (c @ c - rad ** 2) / np.sum(RAYS ** 2, axis=2)
    z = np.where(disc > 0, b - np.sqrt(np.clip(disc, 0, None)), 3.5)  # z of the near surface (rays have z = 1)
    r = label_depth(to_mm(z), K, [0.0, 0.0, 1.3], SIM.pattern)
    assert not r["detected"] and r["reason"].startswith("plane residual too large"), r["reason"]


def test_size_inconsistent_with_the_board():
    # a wall filling the view: set aside, and nothing else is near the seed
    wall = plane_depth([0.2, -0.1, 1.0], [0.0, 0.0, 2.0])
    r = label_depth(to_mm(wall), K, [0.0, 0.0, 2.0], SIM.pattern)
    assert not r["detected"] and r["reason"].startswith("size inconsistent with the board (a flat region"), r["reason"]
    assert "diagonal" in r["reason"]
    # a small square plate (0.15 m) seen whole in front of a far wall: flat and big enough, but too small
    z = np.full((H, W), 4.0)
    plate = (np.abs(RAYS[..., 0] * 0.8) < 0.075) & (np.abs(RAYS[..., 1] * 0.8) < 0.075)
    z[plate] = 0.8
    assert plate.sum() > MIN_POINTS
    r = label_depth(to_mm(z), K, [0.0, 0.0, 0.8], SIM.pattern)
    assert not r["detected"] and r["reason"].startswith("size inconsistent") and "across" in r["reason"]


def test_limit_points_skip_occluders_and_the_image_border():
    """A bar in front of the board's corner and the board's far side out of the image: no limit
    point next to the bar or on the image border; the visible edges keep theirs."""
    T = np.eye(4)
    T[:3, 3] = [-0.15, -0.3, 1.2]  # pattern origin: the board runs off the image's right and bottom
    T_world_cam = SIM.sensor_pose("rgbd_depth", STOPS[0].joints)
    z, mask = SIM.depth_cameras["rgbd_depth"].clean(T_world_cam, None, T_world_cam @ T, SIM.pattern)
    z = np.where(np.isnan(z), 3.0, z)
    bar = (U > 60) & (U < 90) & (V < 60)
    z[bar] = 0.7
    mask &= ~bar
    r = label_depth(to_mm(z), K, [0.1, 0.0, 1.2], SIM.pattern)
    assert r["detected"], r["reason"]
    lim = np.zeros(H * W, bool)
    lim[r["idxs_limit_points"]] = True
    lim = lim.reshape(H, W)
    grown = bar.copy()
    grown[1:] |= bar[:-1]
    grown[:-1] |= bar[1:]
    grown[:, 1:] |= bar[:, :-1]
    grown[:, :-1] |= bar[:, 1:]
    assert not (lim & grown).any()
    assert not lim[0].any() and not lim[-1].any() and not lim[:, 0].any() and not lim[:, -1].any()
    assert lim.sum() > 50 and mask.ravel()[r["idxs"]].all()


def test_labels_from_mask_fill_holes_and_stride():
    mask = np.zeros((20, 30), bool)
    mask[4:16, 5:25] = True
    mask[9, 14] = False  # a hole (a noisy pixel): not an edge
    idxs, lim = labels_from_mask(mask, stride=4)
    rows, cols = np.divmod(lim, 30)
    assert set(zip(rows, cols)) == {(r, c) for r in range(4, 16) for c in range(5, 25)
                                    if r in (4, 15) or c in (5, 24)}
    grid = {(r, c) for r in range(4, 16) for c in range(5, 25) if r % 4 == 0 and c % 4 == 0 and (r, c) != (9, 14)}
    assert set(zip(*np.divmod(idxs, 30))) == grid | set(zip(rows, cols))


def test_bad_input_is_named():
    with pytest.raises(LabellingError, match="camera matrix"):
        label_depth(np.zeros((4, 4), np.uint16), None, [0, 0, 1], SIM.pattern)
    with pytest.raises(LabellingError, match="2-D"):
        label_depth(np.zeros((4, 4, 3), np.uint16), K, [0, 0, 1], SIM.pattern)
    with pytest.raises(LabellingError, match="uint16 millimetres or float metres"):
        label_depth(np.zeros((4, 4), bool), K, [0, 0, 1], SIM.pattern)


def test_a_board_standing_on_the_floor_is_cut_off_it():
    """The board's lower edge 5 mm above the floor: the floor within the plane's inlier distance
    joins it along that edge; the labeller keeps the board (its surface faces another way)."""
    from atom_rviz_calibration.demo.scenario import board_pose
    T = board_pose((1.6, -0.1), np.array([0.5, 0.9, 1.0]), np.random.default_rng(4), SIM.pattern, bottom=0.005,
                   spread=0.3)
    z, truth = SIM.depth("rgbd_depth", STOPS[0].joints, T)
    img = DepthRenderer.noisy_mm(z, 0.002, np.random.default_rng(5))
    r = label_depth(img, K, SIM.board_centre("rgbd_depth", STOPS[0].joints, T), SIM.pattern)
    assert r["detected"], r["reason"]
    assert truth.ravel()[r["idxs"]].mean() > 0.97 and truth.ravel()[r["idxs_limit_points"]].mean() > 0.9
    assert len(r["idxs"]) > 0.9 * truth.sum() / 16
