#!/usr/bin/env python3
"""Waits for RViz's log line from the panel and fails on any pluginlib / class-loading error."""
import os
import re
import threading
import unittest

import rospy
import rostest
from rosgraph_msgs.msg import Log

ERROR_RE = re.compile(r"pluginlib|PluginlibFactory|failed to load|could not load|class_loader", re.I)


class RvizPluginLoad(unittest.TestCase):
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
        ok = found.wait(timeout)
        rospy.sleep(2.0)  # errors logged right after the panel would still be seen
        sub.unregister()
        self.assertTrue(ok, f"{node} never logged {expect!r} within {timeout:.0f} s")
        with lock:
            self.assertEqual([e for e in errors if ERROR_RE.search(e)], [], "RViz logged plugin errors")


if __name__ == "__main__":
    rospy.init_node("test_rviz_plugin_load")
    rostest.rosrun("atom_rviz_calibration", "rviz_plugin_load", RvizPluginLoad)
