#!/usr/bin/env python3
"""rostest: RViz is optional in demo.launch, and it never gets the package's own layout.

RViz is ended with SIGTERM (what closing its window amounts to for roslaunch: the process exits);
5 s later the back end's services must still answer. Waits: RViz up within 150 s (a loaded machine).
"""
import os
import signal
import sys
import time
import unittest

from xmlrpc.client import ServerProxy

import rosgraph
import rospy
import rostest
from std_srvs.srv import Trigger

from atom_rviz_calibration.srv import GetDataset


def node_pid(name):
    """The process id of a running node, or None."""
    try:
        uri = rosgraph.Master("/test").lookupNode(name)
        code, _, pid = ServerProxy(uri).getPid("/test")
        return pid if code == 1 else None
    except (OSError, rosgraph.MasterError):
        return None


class TestRvizOptional(unittest.TestCase):
    def test_rviz_on_a_copy_then_back_end_survives_it(self):
        rospy.init_node("test_demo_rviz_optional")
        self.assertTrue(os.environ.get("DISPLAY"), "needs a display (run under Xvfb)")
        home = rospy.get_param("~ros_home")
        deadline, pid = time.time() + 150, None
        while pid is None and time.time() < deadline:
            pid = node_pid("/rviz")
            time.sleep(0.5)
        self.assertIsNotNone(pid, "RViz never came up")
        copy = os.path.join(home, "atom_rviz_calibration", "demo.rviz")
        self.assertTrue(os.path.isfile(copy), copy)
        cmdline = open(f"/proc/{pid}/cmdline", "rb").read().split(b"\0")
        self.assertIn(copy.encode(), cmdline)  # the copy, not the package's rviz/demo.rviz
        rospy.wait_for_service("/collect_data/get_dataset", timeout=60)
        rospy.wait_for_service("/set_initial_estimate/save_poses", timeout=60)
        os.kill(pid, signal.SIGTERM)
        deadline = time.time() + 20
        while os.path.exists(f"/proc/{pid}") and time.time() < deadline:
            time.sleep(0.2)
        self.assertFalse(os.path.exists(f"/proc/{pid}") and b"Z" not in open(f"/proc/{pid}/stat", "rb").read().split()[2],
                         "RViz did not exit")
        time.sleep(5.0)
        r = rospy.ServiceProxy("/collect_data/get_dataset", GetDataset)()
        self.assertTrue(r.success)
        r = rospy.ServiceProxy("/set_initial_estimate/save_poses", Trigger)()
        self.assertTrue(r.success, r.message)
        self.assertIsNotNone(node_pid("/simulator"), "the simulator ended with RViz")


if __name__ == "__main__":
    rostest.rosrun("atom_rviz_calibration", "demo_rviz_optional", TestRvizOptional, sys.argv)
