#!/usr/bin/env python3
"""rostest: without set_initial_estimate nothing publishes the atomic transforms, so a save is refused
naming each one; set_initial_estimate started -> saved; stopped again -> refused again."""
import shutil
import signal
import subprocess
import sys
import time
import unittest

import rospy
import rostest

from atom_rviz_calibration.srv import SaveCollection

ATOMIC = ["ee_link -> hand_camera_link", "tripod_top -> world_camera_link", "tripod_top -> lidar3d_base_link",
          "base_link -> lidar2d_link"]


def save_until(save, ok, timeout):
    """Call save until its success equals ``ok`` (labelling and TF settle); the last response."""
    deadline = time.time() + timeout
    while True:
        r = save()
        if r.success == ok or time.time() > deadline:
            return r
        time.sleep(0.5)


class TestNoEstimate(unittest.TestCase):
    def test_atomic_transforms_come_only_from_set_initial_estimate(self):
        rospy.init_node("test_backend_no_estimate")
        rospy.wait_for_service("/collect_data/save_collection", timeout=90)
        save = rospy.ServiceProxy("/collect_data/save_collection", SaveCollection)
        r = save()
        deadline = time.time() + 40  # first refusals may be about labelling the first messages
        while "no transform" not in r.message and time.time() < deadline:
            time.sleep(0.5)
            r = save()
        self.assertFalse(r.success, r.message)
        for name in ATOMIC:
            self.assertIn(f"no transform {name} at t = ", r.message)
        self.assertNotIn("world -> base_link", r.message)  # the rest of the robot is on TF
        ie = subprocess.Popen(["rosrun", "atom_rviz_calibration", "set_initial_estimate",
                               f"_config:={rospy.get_param('~config')}",
                               f"_output:={rospy.get_param('~output')}_ie/initial_estimate.urdf"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            r = save_until(save, True, 40)
            self.assertTrue(r.success, r.message)
        finally:
            ie.send_signal(signal.SIGINT)
            try:
                ie.wait(15)
            except subprocess.TimeoutExpired:
                ie.kill()
        time.sleep(1.0)
        r = save_until(save, False, 20)
        self.assertFalse(r.success, r.message)
        self.assertIn("no transform ee_link -> hand_camera_link", r.message)

    @classmethod
    def tearDownClass(cls):
        out = rospy.get_param("~output")
        if out.startswith("/tmp/atom_backend_noie_"):
            shutil.rmtree(out, ignore_errors=True)
            shutil.rmtree(out + "_ie", ignore_errors=True)


if __name__ == "__main__":
    rostest.rosrun("atom_rviz_calibration", "backend_no_estimate", TestNoEstimate, sys.argv)
