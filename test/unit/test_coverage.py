"""Coverage: sigma per sensor and degree of freedom from the information matrix, percentages,
the weakest DOF and its hint, and the per-camera heat map.

Tolerances: sigmas must shrink with more collections (each DOF of each sensor at 12 collections at
most 0.9 x its value at 4); percentages exact (pure arithmetic).
"""
import math
import os

import numpy as np
import pytest

from atom_rviz_calibration.cli.loading import read_dataset
from atom_rviz_calibration.collect import coverage as cov
from atom_rviz_calibration.demo.maker import make_dataset
from atom_rviz_calibration.geometry import Robot

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DESCRIPTION = os.path.join(ROOT, "demo", "urdf", "demo_robot.urdf")


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    folder = tmp_path_factory.mktemp("coverage")
    paths = make_dataset(str(folder), 12, seed=0, labels="perfect", side_files=False)
    d, _, load = read_dataset(paths["dataset"])
    robot = Robot.from_file(DESCRIPTION)
    return d, load, (lambda: robot)


def test_percent_is_target_over_sigma_capped_and_zero_when_unobservable():
    target = cov.target_sigmas(0.005, math.radians(0.1))
    sigma = np.array([0.01, 0.005, 0.001, math.radians(0.2), math.nan, math.radians(0.05)])
    assert cov.percent(sigma, target).tolist() == pytest.approx([50.0, 100.0, 100.0, 50.0, 0.0, 100.0])


def test_summary_names_the_weakest_dof_with_a_plain_hint():
    target = cov.target_sigmas()
    sig = {"cam": np.array([0.001] * 3 + [1e-4] * 3),
           "lidar2d": np.array([0.001, 0.001, 0.001, math.radians(0.4), math.radians(0.2), 1e-4])}
    out = cov.summarise(sig, target, ["cam", "lidar2d"], {"lidar2d": "lidar2d"}, 7)
    assert out["weakest"] == "lidar2d roll"
    assert out["hint"].startswith("lidar2d: tilt the board (lean it left/right)")
    assert not out["sufficient"]
    assert out["percent"][9] == pytest.approx(25.0)
    assert "weakest: lidar2d roll (σ 0.40°, target 0.10°)" in out["message"]
    assert len(out["sigma"]) == 12 and out["n_collections"] == 7


def test_summary_sufficient_when_every_dof_reaches_its_target():
    out = cov.summarise({"cam": np.full(6, 1e-5)}, cov.target_sigmas(), ["cam"])
    assert out["sufficient"] and out["hint"] == "" and out["message"].startswith("coverage 100 %")


def test_unobservable_dof_is_nan_and_weakest():
    out = cov.summarise({"cam": np.array([1e-4, 1e-4, math.nan, 1e-5, 1e-5, 1e-5])}, cov.target_sigmas(), ["cam"])
    assert out["weakest"] == "cam z" and "unobservable" in out["message"] and out["percent"][2] == 0.0


def test_no_collections_is_not_enough_data(demo):
    d, load, desc = demo
    empty = dict(d, collections={})
    out = cov.coverage(empty, load, description=desc)
    assert out["status"] == "not_enough_data" and out["sensors"] == [] and "no collections" in out["message"]


def test_sigma_shrinks_with_more_collections(demo):
    d, load, desc = demo
    keys = sorted(d["collections"])
    few = cov.coverage(d, load, collections=keys[:4], description=desc)
    many = cov.coverage(d, load, collections=keys, description=desc)
    assert few["status"] == many["status"] == "ok", (few["message"], many["message"])
    anchored = d["calibration_config"].get("anchored_sensor")
    assert many["sensors"] == [s for s in d["sensors"] if s != anchored]
    a, b = np.array(few["sigma"]), np.array(many["sigma"])
    assert np.all(np.isfinite(a)) and np.all(np.isfinite(b))
    assert np.all(b <= 0.9 * a), (a, b)
    assert np.mean(many["percent"]) >= np.mean(few["percent"])


def test_broken_dataset_gives_a_message_not_an_exception(demo):
    d, load, desc = demo
    bad = dict(d, calibration_config=dict(d["calibration_config"], calibration_patterns={}))
    out = cov.coverage(bad, load, description=desc)
    assert out["status"] == "not_enough_data" and out["message"].startswith("coverage: ")


def test_heat_map_counts_each_collection_once_per_cell():
    img = np.full((480, 640, 3), 200, np.uint8)
    corners = [np.array([[10, 10], [20, 20], [630, 470]]), np.array([[15, 12]])]
    assert cov.corner_cells(corners[0], 640, 480) == {(0, 0), (5, 7)}
    out = cov.coverage_image(img, corners)
    assert out.shape == img.shape and out.dtype == np.uint8
    assert out.mean() < img.mean()  # dimmed
    # the covered corner cell is greener than an empty one
    assert out[40, 40, 1] > out[240, 320, 1]
    assert cov.coverage_image(None, []).shape == (480, 640, 3)
