#!/usr/bin/env python3
"""Waits for RViz's log line from the panel and fails on any pluginlib / class-loading error.

The line is looked for on /rosout and in RViz's stdout log (roslaunch writes it under
<log dir>/<run_id>/): RViz may log it before this node has subscribed to /rosout.
"""
import glob
import os
import re
import threading
import time
import unittest

import rospy
import rostest
from rosgraph_msgs.msg import Log

ERROR_RE = re.compile(r"pluginlib|PluginlibFactory|failed to load|could not load|class_loader", re.I)


class RvizPluginLoad(unittest.TestCase):
    @staticmethod
    def stdout_log(node):
        """What roslaunch has captured of ``node``'s stdout so far ("" when nothing yet)."""
        log_dir = os.environ.get("ROS_LOG_DIR") or os.path.join(
            os.environ.get("ROS_HOME", os.path.expanduser("~/.ros")), "log")
        run_dir = os.path.join(log_dir, rospy.get_param("/run_id", ""))
        text = ""
        for path in glob.glob(os.path.join(run_dir, node.strip("/") + "-*stdout*.log")):
            with open(path, errors="replace") as f:
                text += f.read()
        return text

    def test_panel_loads(self):
        self.assertTrue(os.environ.get("DISPLAY"), "DISPLAY is not set: run through tools/test.sh, which starts Xvfb")
        node = rospy.get_param("~node", "/rviz")
        expect = rospy.get_param("~expect")
        timeout = float(rospy.get_param("~timeout", 90))
        found, errors, lock = threading.Event(), [], threading.Lock()

        def on_log(msg):
            if msg.name != node:
                return
            if expect in msg.msg:
                found.set()
            if msg.level >= Log.ERROR or ERROR_RE.search(msg.msg):
                with lock:
                    errors.append(msg.msg)

        sub = rospy.Subscriber("/rosout", Log, on_log, queue_size=1000)
        deadline = time.time() + timeout
        while not found.is_set() and time.time() < deadline:
            if expect in self.stdout_log(node):
                found.set()
            found.wait(0.5)
        ok = found.is_set()
        rospy.sleep(2.0)  # errors logged right after the panel would still be seen
        sub.unregister()
        with lock:
            errors.extend(line for line in self.stdout_log(node).splitlines() if ERROR_RE.search(line))
        self.assertTrue(ok, f"{node} never logged {expect!r} within {timeout:.0f} s")
        with lock:
            self.assertEqual([e for e in errors if ERROR_RE.search(e)], [], "RViz logged plugin errors")


if __name__ == "__main__":
    rospy.init_node("test_rviz_plugin_load")
    rostest.rosrun("atom_rviz_calibration", "rviz_plugin_load", RvizPluginLoad)
