#!/usr/bin/env python3
"""write_demo_bag output: every sensor topic, latched /tf_static, sane stamps; rosbag play replays it."""
import os
import subprocess
import tempfile
import threading
import unittest

import rosbag
import rospy
import rostest
from tf2_msgs.msg import TFMessage

from atom_rviz_calibration.nodes.simulator import write_bag

TOPICS = {"/hand_camera/image_raw": "sensor_msgs/Image", "/hand_camera/camera_info": "sensor_msgs/CameraInfo",
          "/world_camera/image_raw": "sensor_msgs/Image", "/lidar3d/points": "sensor_msgs/PointCloud2",
          "/lidar2d/scan": "sensor_msgs/LaserScan", "/joint_states": "sensor_msgs/JointState",
          "/tf_static": "tf2_msgs/TFMessage"}


class DemoBag(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="atom_bag_")
        cls.bag_path = os.path.join(cls.tmp, "demo.bag")
        cls.counts, _ = write_bag(cls.bag_path, n_stops=2, seed=3, rate=2.0, still_time=1.0, move_time=1.0)

    def test_topics_types_and_stamps(self):
        with rosbag.Bag(self.bag_path) as bag:
            info = bag.get_type_and_topic_info().topics
            for topic, mtype in TOPICS.items():
                self.assertIn(topic, info, f"{topic} missing from the bag")
                self.assertEqual(info[topic].msg_type, mtype)
                self.assertGreater(info[topic].message_count, 0)
            self.assertEqual(info["/lidar3d/points"].message_count, self.counts["/lidar3d/points"])
            last = {}
            for topic, msg, t in bag.read_messages(topics=["/hand_camera/image_raw", "/lidar3d/points"]):
                self.assertEqual(msg.header.stamp, t, f"{topic}: header stamp differs from the bag time")
                self.assertGreaterEqual(t, last.get(topic, t))
                last[topic] = t
            conns = [c for c in bag._get_connections(topics=["/tf_static"])]
            self.assertTrue(all(c.header.get("latching") in ("1", b"1") for c in conns), "/tf_static is not latched")

    def test_rosbag_play_replays_tf_static(self):
        got = threading.Event()

        def on_tf(msg):
            if any(t.child_frame_id == "hand_camera_optical_frame" for t in msg.transforms):
                got.set()

        sub = rospy.Subscriber("/tf_static", TFMessage, on_tf)
        proc = subprocess.run(["rosbag", "play", "-q", "--clock", self.bag_path], timeout=120, check=False)
        self.assertEqual(proc.returncode, 0, "rosbag play failed")
        self.assertTrue(got.wait(10), "rosbag play did not deliver /tf_static with the camera's optical frame")
        sub.unregister()


if __name__ == "__main__":
    rospy.init_node("test_demo_bag")
    rostest.rosrun("atom_rviz_calibration", "demo_bag", DemoBag)
