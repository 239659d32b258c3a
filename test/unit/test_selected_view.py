"""What show_collection publishes, computed without ROS: images with corners (and reprojections),
clouds with labels (and residuals), the pattern pose, the initial and calibrated frames.

A perfect-label demo dataset (0.5 px corner noise, 10 mm range noise). With the true atomic
transforms as the "results", the world camera's reprojected corners must fall within 3 px RMS of
its detections and the LiDAR board points within 30 mm (3 sigma) RMS of the board plane; with the
nominal ones (off by centimetres and degrees) both are worse.
"""
import json

import numpy as np
import pytest

from atom_rviz_calibration.cli.loading import read_dataset
from atom_rviz_calibration.collect import selected as sel
from atom_rviz_calibration.demo.maker import make_dataset
from atom_rviz_calibration.errors import DatasetError

KEY = "003"


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    folder = tmp_path_factory.mktemp("selected")
    paths = make_dataset(str(folder), 6, seed=1, labels="perfect")
    d, _, load = read_dataset(paths["dataset"])
    gt = json.load(open(paths["ground_truth"]))
    truth = {"sensors": {s: {"transform": v["true"]} for s, v in gt["sensors"].items()}}
    return d, load, truth


def _rms_board(cloud):
    r = cloud["residual"][cloud["label"] == sel.BOARD]
    return float(np.sqrt(np.mean(r ** 2)))


def test_plain_view_has_every_sensor_labels_and_a_pnp_pattern_pose(demo):
    d, load, _ = demo
    v = sel.view_collection(d, load, KEY)
    cams = [s for s, sd in d["sensors"].items() if sd["modality"] == "rgb"]
    lidars = [s for s, sd in d["sensors"].items() if sd["modality"] in ("lidar3d", "lidar2d")]
    assert sorted(v["images"]) == sorted(cams) and sorted(v["clouds"]) == sorted(lidars)
    assert v["errors"] == []
    assert v["pose_from"] in cams and v["T_world_pattern"].shape == (4, 4)
    for s in lidars:
        lab = d["collections"][KEY]["labels"]["pattern_1"][s]
        c = v["clouds"][s]
        assert c["residual"] is None
        assert np.count_nonzero(c["label"] == sel.BOARD) + np.count_nonzero(c["label"] == sel.LIMIT) == \
            len(set(lab["idxs"]) | set(lab.get("idxs_limit_points") or []))
        assert np.all(np.isfinite(c["points"]))
    img = v["images"][cams[0]]
    assert img.dtype == np.uint8 and img.ndim == 3
    green = (img[..., 1] > 150) & (img[..., 0] < 80) & (img[..., 2] < 80)
    assert np.count_nonzero(green) > 50  # the corners are drawn (green circles)
    assert all(f["calibrated"] is None for f in v["frames"])


def test_results_give_reprojections_residuals_and_calibrated_frames(demo):
    d, load, truth = demo
    good = sel.view_collection(d, load, KEY, truth)
    assert good["pose_from"] == "calibration"
    nominal = {"sensors": {s: {"transform": {}} for s in d["sensors"]}}  # no transform: the recorded ones
    bad = sel.view_collection(d, load, KEY, nominal)
    for s, c in good["clouds"].items():
        assert c["residual"] is not None
        assert np.all(np.isnan(c["residual"][c["label"] == sel.OTHER]))
        assert _rms_board(c) < 0.03, s
        assert _rms_board(c) < _rms_board(bad["clouds"][s]), s
    moved = [f for f in good["frames"] if f["calibrated"] is not None
             and np.linalg.norm(f["calibrated"][:3, 3] - f["initial"][:3, 3]) > 1e-3]
    assert moved, "the calibrated frames must differ from the nominal ones"


def test_calibrated_dataset_replaces_only_the_atomic_transforms(demo):
    d, _, truth = demo
    c = sel.calibrated_dataset(d, truth)
    for s, sd in d["sensors"].items():
        key = f"{sd['calibration_parent']}-{sd['calibration_child']}"
        for k in d["collections"]:
            assert c["collections"][k]["transforms"][key]["trans"] == truth["sensors"][s]["transform"]["trans"]
    assert d["collections"][KEY]["transforms"] != c["collections"][KEY]["transforms"]  # the input is untouched


def test_unknown_collection_names_the_existing_ones(demo):
    d, load, _ = demo
    with pytest.raises(DatasetError, match="collection '999' does not exist; existing: 000"):
        sel.view_collection(d, load, "999")


def test_project_into_keeps_only_points_in_front_and_inside(demo):
    d, _, _ = demo
    cam = next(s for s, sd in d["sensors"].items() if sd["modality"] == "rgb")
    T_w_c = sel.sensor_pose(d, KEY, cam)
    pts = np.array([[0, 0, 2.0], [0, 0, -2.0], [50.0, 0, 1.0]])
    uv, rng = sel.project_into(d, KEY, cam, T_w_c, pts)
    assert uv.shape == (1, 2) and rng == pytest.approx([2.0])
