"""The demo's RGB-D camera: depth rendered from the true robot (geometry, noise growing with
depth^2, millimetres), in the simulator's stream and in the dataset maker (perfect and detected
labels), and calibrated from a demo dataset.

Tolerances: board pixels within 1e-6 m of the true board plane (noise-free); noise sigma within
10 % of 2 mm x z^2 at 1 m and 2 m; detected labels only on true board pixels; the depth sensor
within 5 mm / 0.3 deg after calibration (12 detected collections)."""
import json
import os

import cv2
import numpy as np
import pytest

from atom_rviz_calibration import dataset as dl
from atom_rviz_calibration.demo import robot
from atom_rviz_calibration.demo.depthcam import DepthRenderer
from atom_rviz_calibration.demo.maker import make_dataset
from atom_rviz_calibration.demo.scenario import scenario
from atom_rviz_calibration.demo.sim import DemoSim
from atom_rviz_calibration.demo.stream import Stream
from atom_rviz_calibration.geometry import Robot, invert, transform_error
from atom_rviz_calibration.optim import Options, build_problem, calibrate, initial_state, load_truth

SIM = DemoSim(1)
K, _, W, H = robot.camera_matrix("rgbd_depth")


def test_depth_geometry_from_the_true_robot():
    st = scenario(2, 1, SIM.pattern)[0]
    z, mask = SIM.depth("rgbd_depth", st.joints, st.T_world_pattern)
    assert z.shape == (H, W) == (240, 320) and mask.sum() > 2000
    assert np.isfinite(z).mean() > 0.9  # the room and the floor return too
    v, u = np.nonzero(mask)
    pts = np.column_stack([(u - K[0, 2]) / K[0, 0], (v - K[1, 2]) / K[1, 1], np.ones(len(u))]) * z[mask][:, None]
    T = invert(SIM.sensor_pose("rgbd_depth", st.joints)) @ st.T_world_pattern  # the TRUE pose
    local = (pts - T[:3, 3]) @ T[:3, :3]
    assert np.abs(local[:, 2]).max() < 1e-6 and SIM.pattern.contains(local[:, :2]).all()
    nominal = invert(SIM.sensor_pose("rgbd_depth", st.joints, true=False)) @ st.T_world_pattern
    assert np.abs((pts - nominal[:3, 3]) @ nominal[:3, 2]).max() > 0.005  # the nominal mount is off


@pytest.mark.parametrize("z0", [1.0, 2.0])
def test_depth_noise_grows_with_the_square_of_the_depth(z0):
    T = np.eye(4)
    T[:3, 3] = [0.0, 0.0, z0]
    T_world_pattern = T.copy()
    T_world_pattern[:3, 3] -= [0.3, 0.21, 0.0]  # the board's centre on the optical axis
    z, mask = SIM.depth_cameras["rgbd_depth"].clean(np.eye(4), None, T_world_pattern, SIM.pattern)
    img = DepthRenderer.noisy_mm(z, 0.002, np.random.default_rng(3))
    assert img.dtype == np.uint16 and (img[~np.isfinite(z)] == 0).all()
    err = img[mask] / 1000.0 - z[mask]
    assert abs(err.mean()) < 2e-4 and np.std(err) == pytest.approx(0.002 * z0 ** 2, rel=0.1)


def test_stream_depth_frames_get_fresh_noise():
    s = Stream(seed=2, n_stops=2)
    a, b = s.depth("rgbd_depth", 0.2), s.depth("rgbd_depth", 0.3)  # same stop
    assert a.shape == (H, W) and a.dtype == np.uint16 and not np.array_equal(a, b)
    both = (a > 0) & (b > 0)
    z = a[both] / 1000.0
    diff = np.abs(a[both].astype(float) - b[both]) / 1000.0 / z ** 2  # two draws: sigma * sqrt(2) at 1 m
    assert np.mean(diff) == pytest.approx(np.sqrt(2) * np.sqrt(2 / np.pi) * robot.DEPTH_NOISE_AT_1M, rel=0.15)
    rgb = s.image("rgbd_rgb", 0.2)
    assert rgb.shape == (480, 640, 3)


@pytest.fixture(scope="module")
def detected(tmp_path_factory):
    return make_dataset(str(tmp_path_factory.mktemp("rgbd")), 12, seed=1, labels="detect", side_files=False)


def test_dataset_depth_images_and_labels(detected, tmp_path):
    folder = os.path.dirname(detected["dataset"])
    ds = dl.load_dataset(detected["dataset"], check_files=True)
    with open(detected["ground_truth"]) as f:
        gt = json.load(f)
    assert ds["sensors"]["rgbd_depth"]["modality"] == "depth" and ds["sensors"]["rgbd_depth"]["camera_info"]["width"] == W
    assert gt["depth_noise_at_1m_m"] == robot.DEPTH_NOISE_AT_1M and "rgbd_depth" in gt["sensors"]
    found = 0
    for key, col in ds["collections"].items():
        data = col["data"]["rgbd_depth"]
        assert data["encoding"] == "16UC1" and (data["height"], data["width"]) == (H, W)
        img = cv2.imread(os.path.join(folder, data["data_file"]), cv2.IMREAD_UNCHANGED)
        assert img.dtype == np.uint16 and img.shape == (H, W)
        lab = col["labels"]["pattern_1"]["rgbd_depth"]
        joints = {k: v["position"] for k, v in col["joints"].items()}
        T_wp = np.array(gt["collections"][key]["T_world_pattern"]["matrix"])
        _, truth = SIM.depth("rgbd_depth", joints, T_wp)
        if lab["detected"]:
            found += 1
            assert truth.ravel()[lab["idxs"]].all()
        else:
            assert truth.sum() < 2000 or gt["collections"][key]["kind"] == "side"
    assert found >= 9
    perfect = make_dataset(str(tmp_path / "p"), 4, seed=1, labels="perfect")
    pds = dl.load_dataset(perfect["dataset"])
    for key, col in pds["collections"].items():  # the ray caster's truth, in the labeller's format
        lab = col["labels"]["pattern_1"]["rgbd_depth"]
        assert lab["detected"] and set(lab["idxs_limit_points"]) <= set(lab["idxs"])
        joints = {k: v["position"] for k, v in col["joints"].items()}
        with open(perfect["ground_truth"]) as f:
            T_wp = np.array(json.load(f)["collections"][key]["T_world_pattern"]["matrix"])
        assert SIM.depth("rgbd_depth", joints, T_wp)[1].ravel()[lab["idxs"]].all()


def test_depth_sensor_calibrated_from_the_demo_dataset(detected):
    folder = os.path.dirname(detected["dataset"])
    ds = dl.load_dataset(detected["dataset"])
    truth = load_truth(detected["ground_truth"], ds)
    pb = build_problem(ds, lambda c, s: dl.load_sensor_data(folder, ds, c, s),
                       Options(noisy_initial_guess=(0.05, 0.05), seed=1,
                               description=lambda: Robot.from_file(detected["nominal_urdf"])))
    out = calibrate(pb, initial_state(pb))
    assert out.verdict == "converged", out.message
    for s in ("rgbd_depth", "rgbd_rgb"):
        et, er = transform_error(out.result.state.A[s], truth[s])
        assert et < 0.005 and np.rad2deg(er) < 0.3, (s, et, np.rad2deg(er))
    assert out.noise["rgbd_depth"]["estimated"] == pytest.approx(robot.DEPTH_NOISE_AT_1M, rel=0.2)
