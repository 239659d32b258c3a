#!/usr/bin/env python3
"""rostest: a pose typed in the panel reaches every marker client; every change is on ~poses.

Tolerances: poses through messages 1e-6 m / 1e-6 (quaternion components); waits 5 s of wall clock.
"""
import io
import json
import os
import shutil
import sys
import tempfile
import threading
import time
import unittest

import rospy
import rostest
from std_srvs.srv import Trigger
from visualization_msgs.msg import InteractiveMarkerFeedback, InteractiveMarkerUpdate

from atom_rviz_calibration.cli.config_tool import run as config_tool
from atom_rviz_calibration.msg import SensorPoses

NS = "/set_initial_estimate"
SENSOR, PARENT = "lidar3d", "tripod_top"
TOL = 1e-6


class TestFeedback(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_backend_initial_estimate_feedback")
        cls.lock = threading.RLock()
        cls.updates, cls.poses = [], []
        rospy.Subscriber(NS + "/update", InteractiveMarkerUpdate, cls._on_update, queue_size=100)
        rospy.Subscriber(NS + "/poses", SensorPoses, cls._on_poses, queue_size=100)
        cls.pub = rospy.Publisher(NS + "/feedback", InteractiveMarkerFeedback, queue_size=10)
        rospy.wait_for_service(f"{NS}/save_poses", timeout=60)
        deadline = time.time() + 20
        while cls.pub.get_num_connections() == 0 and time.time() < deadline:
            time.sleep(0.1)
        time.sleep(1.5)  # past the server's 1 s "conflicting clients" guard of a new marker

    @classmethod
    def _on_update(cls, msg):
        with cls.lock:
            cls.updates.extend(p for p in msg.poses if p.name == SENSOR)

    @classmethod
    def _on_poses(cls, msg):
        with cls.lock:
            cls.poses.append(msg)

    def send(self, xyz, client="/rviz/atom_panel"):
        fb = InteractiveMarkerFeedback(client_id=client, marker_name=SENSOR,
                                       event_type=InteractiveMarkerFeedback.POSE_UPDATE)
        fb.header.frame_id = PARENT
        fb.pose.position.x, fb.pose.position.y, fb.pose.position.z = xyz
        fb.pose.orientation.w = 1.0
        self.pub.publish(fb)

    def wait_for(self, what, timeout=5.0):
        deadline = time.time() + timeout
        while time.time() < deadline:
            with self.lock:
                got = what()
            if got is not None:
                return got
            time.sleep(0.05)
        return None

    def last_pose(self, sensor=SENSOR):
        with self.lock:
            if not self.poses:
                return None
            m = self.poses[-1]
        i = m.sensors.index(sensor)
        return m.poses[i], m.changed_since_save[i], m

    @staticmethod
    def near(p, xyz):
        return max(abs(p.position.x - xyz[0]), abs(p.position.y - xyz[1]), abs(p.position.z - xyz[2])) < TOL

    def test_1_poses_latched_at_start_every_editable_sensor(self):
        got = self.wait_for(lambda: self.poses[-1] if self.poses else None)
        self.assertIsNotNone(got, "nothing on /set_initial_estimate/poses")
        self.assertEqual(list(got.sensors), ["hand_camera", "lidar3d", "lidar2d"])  # world_camera anchored
        self.assertEqual(len(got.poses), 3)
        self.assertEqual(list(got.changed_since_save), [False, False, False])
        self.assertEqual(got.parent_links[got.sensors.index(SENSOR)], PARENT)

    def test_2_typed_pose_is_sent_to_every_marker_client(self):
        xyz = (0.31, -0.12, 0.45)
        with self.lock:
            self.updates.clear()
        self.send(xyz)
        up = self.wait_for(lambda: next((p for p in self.updates if self.near(p.pose, xyz)), None))
        self.assertIsNotNone(up, "the typed pose never reached the marker clients (/set_initial_estimate/update)")
        self.assertEqual(up.header.frame_id, PARENT)

    def test_3_drag_is_published_on_poses(self):
        xyz = (0.5, 0.25, -0.1)
        self.send(xyz)
        self.send(xyz)
        got = self.wait_for(lambda: self.poses[-1] if self.poses and self.near(
            self.poses[-1].poses[self.poses[-1].sensors.index(SENSOR)], xyz) else None)
        self.assertIsNotNone(got, "a drag did not reach /set_initial_estimate/poses")
        self.assertTrue(got.changed_since_save[got.sensors.index(SENSOR)])
        self.assertFalse(got.changed_since_save[got.sensors.index("lidar2d")])

    def test_4_save_then_reset_are_published(self):
        r = rospy.ServiceProxy(f"{NS}/save_poses", Trigger)()
        self.assertTrue(r.success, r.message)
        got = self.wait_for(lambda: self.last_pose() if not self.last_pose()[1] else None)
        self.assertIsNotNone(got, "a save did not clear changed_since_save")
        pose = got[0]
        saved = (pose.position.x, pose.position.y, pose.position.z)
        self.send((saved[0] + 0.2, saved[1], saved[2]))
        self.assertIsNotNone(self.wait_for(lambda: True if self.last_pose()[1] else None))
        r = rospy.ServiceProxy(f"{NS}/{SENSOR}/reset_pose", Trigger)()
        self.assertTrue(r.success, r.message)
        got = self.wait_for(lambda: self.last_pose() if not self.last_pose()[1] else None)
        self.assertIsNotNone(got, "a reset was not published")
        self.assertTrue(self.near(got[0], saved))

    def test_5_reload_config_says_what_changed_or_what_needs_a_restart(self):
        reload = rospy.ServiceProxy(f"{NS}/reload_config", Trigger)
        r = reload()
        self.assertTrue(r.success, r.message)
        self.assertIn("nothing changed", r.message)
        original = rospy.get_param(f"{NS}/config")
        work = tempfile.mkdtemp(prefix="atom_reload_ie_")
        try:
            for changes, ok, words in (({"sensors.lidar3d.topic_name": "/other/points"}, True,
                                        "does not use sensors.lidar3d.topic_name"),
                                       ({"anchored_sensor": "hand_camera"}, False, "anchored_sensor")):
                path = os.path.join(work, "config.yml")
                shutil.copy(original, path)
                code, reply = config_tool(["save", path], stdin=io.StringIO(json.dumps({"changes": changes})))
                self.assertEqual(code, 0, reply)
                rospy.set_param(f"{NS}/config", path)
                r = reload()
                self.assertEqual(r.success, ok, r.message)
                self.assertIn(words, r.message)
            with open(path, "w") as f:
                f.write("sensors: [")
            r = reload()
            self.assertFalse(r.success)
            self.assertIn("cannot be used", r.message)
        finally:
            rospy.set_param(f"{NS}/config", original)
            shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    rostest.rosrun("atom_rviz_calibration", "backend_initial_estimate_feedback", TestFeedback, sys.argv)
