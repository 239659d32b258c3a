#!/usr/bin/env python3
"""rostest: one minute of collect_data on a real-size stream faster than it labels.

Asserts: every sensor gets labelled; the camera and the LiDAR drop frames (their labelling is
slower than 30 Hz / 10 Hz) and the readiness counts add up (received = labelled + dropped + the
frames not reached yet, at most the buffer's 20, less those a save had labelled after a drop); the node's RSS after a 20 s warm-up grows by
less than 250 MB in the following 60 s (a leak of one 1080p frame per message would be
~190 MB/s); every Save Collection answers within 5 s (its waits are bounded by ~sync_wait).
"""
import os
import shutil
import time
import unittest
import xmlrpc.client

import rosgraph
import rospy
import rostest

from atom_rviz_calibration.msg import CollectReadiness
from atom_rviz_calibration.srv import SaveCollection


def rss_mb(pid):
    with open(f"/proc/{pid}/status") as f:
        return next(int(line.split()[1]) / 1024.0 for line in f if line.startswith("VmRSS:"))


class TestSoakShort(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_soak_short")
        rospy.wait_for_service("/collect_data/save_collection", timeout=120)
        cls.save = rospy.ServiceProxy("/collect_data/save_collection", SaveCollection)
        uri = rosgraph.Master("/test_soak_short").lookupNode("/collect_data")
        cls.pid = xmlrpc.client.ServerProxy(uri).getPid("/test_soak_short")[2]

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(rospy.get_param("~output"), ignore_errors=True)

    def readiness(self):
        return rospy.wait_for_message("/collect_data/readiness", CollectReadiness, timeout=10)

    def test_drops_bounded_memory_and_saves_answer(self):
        deadline = time.monotonic() + 150
        while min(self.readiness().labelled or [0]) == 0:
            self.assertLess(time.monotonic(), deadline, "some sensor was never labelled")
            time.sleep(1.0)
        time.sleep(20.0)  # warm-up: the buffers fill
        rss, answers, saves = [rss_mb(self.pid)], [], 0
        t0 = time.monotonic()
        while time.monotonic() - t0 < 60.0:
            time.sleep(5.0)
            rss.append(rss_mb(self.pid))
            if len(rss) % 3 == 0:
                tic = time.monotonic()
                r = self.save()
                answers.append(time.monotonic() - tic)
                saves += 1
                self.assertTrue(r.message.startswith(("saved collection", "not saved: ")), r.message)
        growth = max(rss[-3:]) - max(rss[:3])
        print(f"RSS MB every 5 s: {[round(x) for x in rss]}; save answers s: {[round(a, 2) for a in answers]}")
        self.assertLess(growth, 250.0, rss)
        self.assertLess(max(answers), 5.0, answers)
        r = self.readiness()
        counts = {s: (r.received[i], r.labelled[i], r.dropped[i], r.label_ms[i]) for i, s in enumerate(r.sensors)}
        print(f"sensor: received, labelled, dropped, ms a label: {counts}")
        for s in ("cam_hd", "lidar"):
            received, labelled, dropped, ms = counts[s]
            self.assertGreater(dropped, 0, (s, counts[s]))
            self.assertGreater(labelled, 0, (s, counts[s]))
            self.assertGreater(ms, 0.0, (s, counts[s]))
        for s, (received, labelled, dropped, _) in counts.items():
            # every message is labelled, dropped or still waiting (~buffer_frames, 20). The counters are
            # read while messages keep arriving and a save may label a dropped one: they must agree
            # within the buffer, two per save and 5 % of what arrived
            slack = 20 + 2 * saves + 0.05 * received
            self.assertLessEqual(abs(received - labelled - dropped), slack, (s, counts[s]))


if __name__ == "__main__":
    rostest.rosrun("atom_rviz_calibration", "test_soak_short", TestSoakShort)
