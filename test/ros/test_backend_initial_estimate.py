#!/usr/bin/env python3
"""rostest: set_initial_estimate moves, saves and resets atomic transforms as the panel asks.

Tolerances: TF translations 1e-5 m, rotations 1e-5 rad (float64 through /tf); the saved URDF
origin 1e-6 m / 1e-6 rad (printed with 9 significant digits).
"""
import math
import os
import sys
import time
import unittest

import numpy as np
import rospy
import rosservice
import rostest
import tf2_ros
from rosgraph_msgs.msg import Log
from std_msgs.msg import String
from std_srvs.srv import Trigger
from tf2_msgs.msg import TFMessage
from visualization_msgs.msg import InteractiveMarkerFeedback, InteractiveMarkerInit

from atom_rviz_calibration.geometry import transforms as tf
from atom_rviz_calibration.srv import GetSensorInteractiveMarker, SetSensorInteractiveMarker
from atom_rviz_calibration.geometry import Robot

NS = "/set_initial_estimate"
SENSOR, PARENT, CHILD, JOINT = "lidar3d", "tripod_top", "lidar3d_base_link", "lidar3d_joint"


class TestInitialEstimate(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_backend_initial_estimate")
        cls.output = rospy.get_param("~output")
        if os.path.exists(cls.output):
            os.remove(cls.output)
        cls.buffer = tf2_ros.Buffer()
        cls.listener = tf2_ros.TransformListener(cls.buffer)
        cls.pub = rospy.Publisher(NS + "/feedback", InteractiveMarkerFeedback, queue_size=10)
        rospy.wait_for_service(f"{NS}/{SENSOR}/get_sensor_interactive_marker", timeout=60)
        deadline = time.time() + 20
        while cls.pub.get_num_connections() == 0 and time.time() < deadline:
            time.sleep(0.1)

    # helpers -------------------------------------------------------------------------------
    def lookup(self, parent=PARENT, child=CHILD):
        t = self.buffer.lookup_transform(parent, child, rospy.Time(0), rospy.Duration(10))
        return tf.matrix_from_trans_quat(*self._tq(t))

    @staticmethod
    def _tq(t):
        tr, r = t.transform.translation, t.transform.rotation
        return [tr.x, tr.y, tr.z], [r.x, r.y, r.z, r.w]

    def wait_tf(self, T_want, parent=PARENT, child=CHILD, timeout=5.0):
        deadline = time.time() + timeout
        while True:
            T = self.lookup(parent, child)
            dt, dr = tf.transform_error(T, T_want)
            if (dt < 1e-5 and dr < 1e-5) or time.time() > deadline:
                return T
            time.sleep(0.05)

    def feedback(self, marker, event, pose_T=None, entry=0, frame=PARENT, raw=None):
        fb = InteractiveMarkerFeedback(client_id="/rviz/atom_panel", marker_name=marker, event_type=event,
                                       menu_entry_id=entry)
        fb.header.frame_id = frame
        fb.header.stamp = rospy.Time.now()
        if pose_T is not None:
            t, q = tf.trans_quat_from_matrix(pose_T)
            raw = list(t) + list(q)
        if raw is not None:
            p, o = fb.pose.position, fb.pose.orientation
            p.x, p.y, p.z, o.x, o.y, o.z, o.w = raw
        else:
            fb.pose.orientation.w = 1.0
        self.pub.publish(fb)

    def move(self, T):
        self.feedback(SENSOR, InteractiveMarkerFeedback.POSE_UPDATE, T)
        return self.wait_tf(T)

    def menu(self, marker, entry):
        self.feedback(marker, InteractiveMarkerFeedback.MENU_SELECT, entry=entry, frame="world")

    # tests (run in name order) ---------------------------------------------------------------
    def test_1_markers_menus_and_anchored_sensor(self):
        init = rospy.wait_for_message(NS + "/update_full", InteractiveMarkerInit, timeout=20)
        markers = {m.name: m for m in init.markers}
        self.assertEqual(set(markers), {"menu", "hand_camera", "hand_camera_menu", "lidar3d", "lidar3d_menu",
                                        "lidar2d", "lidar2d_menu"})  # world_camera is anchored: no marker
        self.assertEqual(markers[SENSOR].header.frame_id, PARENT)
        self.assertEqual([(e.id, e.title) for e in markers["menu"].menu_entries],
                         [(1, "Save sensors configuration"), (2, "Reset all sensors to initial configuration")])
        self.assertEqual([(e.id, e.title) for e in markers["lidar3d_menu"].menu_entries],
                         [(1, "Reset lidar3d to initial configuration")])
        names = rosservice.get_service_list()
        self.assertIn(f"{NS}/hand_camera/set_sensor_interactive_marker", names)
        # the original ATOM panel lists the sensors from the parameter server
        self.assertEqual(rospy.get_param("/sensors/hand_camera/parent_link"), "ee_link")
        self.assertEqual(rospy.get_param("/sensors/lidar2d/topic_name"), "/lidar2d/scan")
        self.assertFalse([n for n in names if n.startswith(f"{NS}/world_camera/")], names)

    def test_1b_atomic_tf_rate_at_least_10_hz(self):
        stamps = []

        def cb(msg):
            stamps.extend(t.header.stamp.to_sec() for t in msg.transforms if t.child_frame_id == CHILD)
        sub = rospy.Subscriber("/tf", TFMessage, cb)
        time.sleep(3.0)
        sub.unregister()
        self.assertGreaterEqual(len(stamps), 30, "fewer than 10 Hz over 3 s")

    def test_2_get_set_services(self):
        get = rospy.ServiceProxy(f"{NS}/{SENSOR}/get_sensor_interactive_marker", GetSensorInteractiveMarker)
        set_ = rospy.ServiceProxy(f"{NS}/{SENSOR}/set_sensor_interactive_marker", SetSensorInteractiveMarker)
        r = get()
        self.assertTrue(r.visible)
        self.assertAlmostEqual(r.scale, 0.3, places=5)
        self.assertTrue(set_(visible=False, scale=0.5).success)
        r = get()
        self.assertFalse(r.visible)
        self.assertAlmostEqual(r.scale, 0.5, places=5)
        for bad in (0.0, -1.0, float("nan")):
            r = set_(visible=True, scale=bad)
            self.assertFalse(r.success)
            self.assertIn("scale", r.message)
        self.assertAlmostEqual(get().scale, 0.5, places=5)
        self.assertTrue(set_(visible=True, scale=0.3).success)

    def test_3_pose_update_moves_tf_save_writes_urdf(self):
        T0 = self.lookup()
        T_world_lidar0 = self.lookup("world", "lidar3d")
        delta = tf.matrix_from_rotvec_trans([0.0, 0.0, math.radians(10.0)], [0.10, -0.05, 0.02])
        T1 = tf.concat(T0, delta)
        T = self.move(T1)
        dt, dr = tf.transform_error(T, T1)
        self.assertLess(dt, 1e-5)
        self.assertLess(dr, 1e-5)
        time.sleep(1.0)  # nobody else (robot_state_publisher) publishes the joint: it stays moved
        dt, dr = tf.transform_error(self.lookup(), T1)
        self.assertLess(dt, 1e-5)
        # the sensor's data frame (child of a fixed joint published by robot_state_publisher) follows
        T_world_lidar1 = self.lookup("world", "lidar3d")
        moved, _ = tf.transform_error(T_world_lidar1, T_world_lidar0)
        self.assertGreater(moved, 0.05)
        self.menu("menu", 1)  # Save sensors configuration
        deadline = time.time() + 10
        while not os.path.exists(self.output) and time.time() < deadline:
            time.sleep(0.1)
        self.assertTrue(os.path.exists(self.output), self.output)
        status = rospy.wait_for_message(NS + "/status", String, timeout=10).data
        self.assertEqual(status, f"saved the initial estimate to {self.output}")
        saved = Robot(open(self.output).read()).joints[JOINT].origin
        dt, dr = tf.transform_error(saved, T1)
        self.assertLess(dt, 1e-6)
        self.assertLess(dr, 1e-6)
        self.__class__.T_saved = T1

    def test_4_reset_restores_last_saved_pose(self):
        T_saved = self.T_saved
        self.move(tf.concat(T_saved, tf.matrix_from_rotvec_trans([0.2, 0, 0], [0, 0.3, 0])))
        self.menu("lidar3d_menu", 1)  # Reset lidar3d
        dt, dr = tf.transform_error(self.wait_tf(T_saved), T_saved)
        self.assertLess(dt, 1e-5)
        self.assertLess(dr, 1e-5)
        self.move(tf.concat(T_saved, tf.transform(t=[0, 0, 0.4])))
        self.menu("menu", 2)  # Reset all
        dt, _ = tf.transform_error(self.wait_tf(T_saved), T_saved)
        self.assertLess(dt, 1e-5)

    def test_5_bad_feedback_is_ignored_node_survives(self):
        T = self.lookup()
        self.feedback("no_such_marker", InteractiveMarkerFeedback.POSE_UPDATE, tf.transform(t=[1, 2, 3]))
        self.feedback(SENSOR, InteractiveMarkerFeedback.POSE_UPDATE, raw=[float("nan"), 0, 0, 0, 0, 0, 1])
        self.feedback(SENSOR, InteractiveMarkerFeedback.POSE_UPDATE, raw=[0, 0, 0, 0, 0, 0, 3.0])
        self.feedback(SENSOR, InteractiveMarkerFeedback.POSE_UPDATE, tf.transform(t=[1, 0, 0]), frame="world")
        self.feedback(SENSOR, InteractiveMarkerFeedback.MENU_SELECT, entry=99)
        self.menu("menu", 7)
        time.sleep(1.5)
        dt, dr = tf.transform_error(self.lookup(), T)
        self.assertLess(dt, 1e-9)
        self.assertLess(dr, 1e-9)
        get = rospy.ServiceProxy(f"{NS}/{SENSOR}/get_sensor_interactive_marker", GetSensorInteractiveMarker)
        self.assertTrue(get().visible)  # still answering
        self.assertTrue(np.all(np.isfinite(T)))

    def test_6_trigger_services_answer_directly(self):
        names = rosservice.get_service_list()
        for name in (f"{NS}/save_poses", f"{NS}/reset_all_poses", f"{NS}/lidar3d/reset_pose",
                     f"{NS}/hand_camera/reset_pose", f"{NS}/lidar2d/reset_pose"):
            self.assertIn(name, names)
        self.assertNotIn(f"{NS}/world_camera/reset_pose", names)  # anchored: no marker, nothing to reset
        save = rospy.ServiceProxy(f"{NS}/save_poses", Trigger)
        reset_one = rospy.ServiceProxy(f"{NS}/{SENSOR}/reset_pose", Trigger)
        reset_all = rospy.ServiceProxy(f"{NS}/reset_all_poses", Trigger)
        T2 = self.move(tf.concat(self.T_saved, tf.matrix_from_rotvec_trans([0, 0, 0.1], [0.03, 0, 0])))
        r = save()
        self.assertTrue(r.success, r.message)
        self.assertEqual(r.message, f"saved the initial estimate to {self.output}")
        self.assertEqual(rospy.wait_for_message(NS + "/status", String, timeout=10).data, r.message)
        dt, dr = tf.transform_error(Robot(open(self.output).read()).joints[JOINT].origin, T2)
        self.assertLess(dt, 1e-6)
        self.assertLess(dr, 1e-6)
        self.move(tf.concat(T2, tf.transform(t=[0, 0.2, 0])))
        r = reset_one()
        self.assertTrue(r.success, r.message)
        self.assertEqual(r.message, f"{SENSOR} reset to its last saved pose")
        dt, dr = tf.transform_error(self.wait_tf(T2), T2)
        self.assertLess(dt, 1e-5)
        self.assertLess(dr, 1e-5)
        self.move(tf.concat(T2, tf.transform(t=[0.2, 0, 0])))
        r = reset_all()
        self.assertTrue(r.success and "all sensors" in r.message, r.message)
        dt, _ = tf.transform_error(self.wait_tf(T2), T2)
        self.assertLess(dt, 1e-5)

    def test_7_failed_save_answers_false_with_the_reason(self):
        os.remove(self.output)
        os.mkdir(self.output)  # the save target is now a directory: the write must fail
        try:
            r = rospy.ServiceProxy(f"{NS}/save_poses", Trigger)()
            self.assertFalse(r.success)
            self.assertTrue(r.message.startswith("not saved: ") and self.output in r.message, r.message)
            self.assertTrue(os.path.isdir(self.output))
        finally:
            os.rmdir(self.output)
        self.assertTrue(rospy.ServiceProxy(f"{NS}/save_poses", Trigger)().success)
        self.assertTrue(os.path.isfile(self.output))

    def test_8_clicks_on_the_menu_markers_log_no_traceback(self):
        logged = []
        sub = rospy.Subscriber("/rosout", Log, logged.append)  # every node publishes here
        time.sleep(1.0)
        for marker in ("menu", f"{SENSOR}_menu"):
            for event in (InteractiveMarkerFeedback.KEEP_ALIVE, InteractiveMarkerFeedback.POSE_UPDATE,
                          InteractiveMarkerFeedback.BUTTON_CLICK, InteractiveMarkerFeedback.MOUSE_DOWN,
                          InteractiveMarkerFeedback.MOUSE_UP):
                self.feedback(marker, event, frame="world")
                time.sleep(0.05)
        self.menu("menu", 2)  # a menu entry still works after them
        status = rospy.wait_for_message(NS + "/status", String, timeout=10).data
        time.sleep(1.5)
        sub.unregister()
        self.assertEqual(status, "all sensors reset to their last saved poses")
        noise = [m.msg for m in logged if m.name == NS and (m.level >= Log.ERROR or "Traceback" in m.msg)]
        self.assertEqual(noise, [])
        self.assertTrue(any(m.name == NS for m in logged), "no log line of the node seen on /rosout")


    def test_9_atom_panels_pose_without_a_rotation_moves_the_translation_only(self):
        # ATOM's own panel: no frame_id, its roll / pitch / yaw boxes in x / y / z and w = 0
        logged = []
        sub = rospy.Subscriber("/rosout", Log, logged.append)
        time.sleep(1.0)
        T0 = self.lookup()
        T_want = T0.copy()
        T_want[:3, 3] += [0.05, 0.0, -0.02]
        fb = InteractiveMarkerFeedback(client_id="/rviz/MoveSensors-InteractiveMarker", marker_name=SENSOR,
                                       event_type=InteractiveMarkerFeedback.POSE_UPDATE, menu_entry_id=0)
        fb.pose.position.x, fb.pose.position.y, fb.pose.position.z = T_want[:3, 3]
        self.pub.publish(fb)  # orientation all zeros
        dt, dr = tf.transform_error(self.wait_tf(T_want), T_want)
        self.assertLess(dt, 1e-5)
        self.assertLess(dr, 1e-5)  # the rotation kept
        deadline, status = time.time() + 10, ""
        while "kept the current rotation" not in status and time.time() < deadline:
            status = rospy.wait_for_message(NS + "/status", String, timeout=10).data
            time.sleep(0.1)
        self.assertIn(f"sensor '{SENSOR}'", status)
        self.assertIn("is all zeros", status)
        time.sleep(1.0)
        sub.unregister()
        warned = [m.msg for m in logged if m.name == NS and m.level == Log.WARN and "kept the current rotation" in m.msg]
        self.assertTrue(warned, "no warning on /rosout")
        # its Reset button: MENU_SELECT entry 1 on "<sensor>_menu", no frame_id (test_8 left the saved poses)
        fb = InteractiveMarkerFeedback(client_id="/rviz/MoveSensors-InteractiveMarker", marker_name=f"{SENSOR}_menu",
                                       event_type=InteractiveMarkerFeedback.MENU_SELECT, menu_entry_id=1)
        self.pub.publish(fb)
        dt, dr = tf.transform_error(self.wait_tf(T0), T0)
        self.assertLess(dt, 1e-5)
        self.assertLess(dr, 1e-5)


if __name__ == "__main__":
    rostest.rosrun("atom_rviz_calibration", "backend_initial_estimate", TestInitialEstimate, sys.argv)
