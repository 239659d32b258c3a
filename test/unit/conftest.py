"""pytest set-up: test the sources in src/ directly, so no build is needed for pure-Python tests.

Generated message/service modules (``atom_rviz_calibration.srv``/``.msg``) live in the catkin
devel space; when it exists its package folder is appended to the package path so tests that
check the generated classes find them.
"""
import glob
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "src"))

import atom_rviz_calibration  # noqa: E402

for devel in glob.glob(os.path.join(ROOT, ".build", "ws", "devel", "lib", "python3*", "dist-packages",
                                    "atom_rviz_calibration")):
    if devel not in atom_rviz_calibration.__path__:
        atom_rviz_calibration.__path__.append(devel)


def pytest_configure(config):
    config.addinivalue_line("markers", "ros: needs ROS 1 (rospy and the catkin workspace); skipped, with that "
                                       "reason, under a Python without ROS (the compatibility matrix's venvs)")


def pytest_collection_modifyitems(config, items):
    import importlib.util
    import pytest
    if importlib.util.find_spec("rospy") is not None:
        return
    skip = pytest.mark.skip(reason="needs ROS 1 (rospy, the catkin workspace): this Python has no rospy")
    for item in items:
        if "ros" in item.keywords:
            item.add_marker(skip)
