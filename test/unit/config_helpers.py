"""Shared fixtures and helpers of the config tests (test_config.py, test_config_save.py)."""
import os
import shutil

import pytest

DATA = os.path.join(os.path.dirname(os.path.abspath(__file__)), "data")
V2 = os.path.join("mmtbot_calibration", "calibration", "config.yml")
URDF_LINKS = {"world", "base_link", "ee_link", "hand_camera_link", "hand_camera_rgb_optical_frame",
              "tripod_left_support", "tripod_right_support", "world_camera_link",
              "world_camera_rgb_optical_frame", "world_camera_depth_optical_frame",
              "3dlidar_base_link", "3dlidar", "2dlidar_base_link", "2dlidar"}


@pytest.fixture
def data(tmp_path, monkeypatch):
    """A writable copy of test/unit/data with the environment its configs need."""
    folder = tmp_path / "data"
    shutil.copytree(DATA, folder)
    monkeypatch.setenv("ATOM_TEST_BAGS", "/bags")
    monkeypatch.setenv("ROS_BAGS", "/rosbags")
    return folder


@pytest.fixture
def resolver(data):
    pkgs = {"mmtbot_description": str(data / "mmtbot_description"),
            "mmtbot_calibration": str(data / "mmtbot_calibration")}
    return pkgs.get


def keys(problems):
    return {p.key for p in problems}


def message(problems, key):
    found = [p.message for p in problems if p.key == key]
    assert found, f"no problem on {key}; got {problems}"
    return found[0]
