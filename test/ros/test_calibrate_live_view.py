#!/usr/bin/env python3
"""rostest: ``calibrate -rv`` shows every sensor's estimate in RViz.

A perfect-label demo dataset of 6 collections. Checks: a ``calibrated/<child_link>`` frame per
sensor with its ``parent_link`` as parent (never the real child frame); the last one published
equals the results' transform (1e-6 m, 1e-6 quaternion components); frames keep coming for at least
1.5 s after the results file is written (the linger is 2 s).
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import threading
import time
import unittest

import rospy
import rostest
from tf2_msgs.msg import TFMessage
from visualization_msgs.msg import MarkerArray

from atom_rviz_calibration.demo.maker import make_dataset


class TestLiveView(unittest.TestCase):
    def test_frames_and_markers_during_and_after_the_run(self):
        rospy.init_node("test_calibrate_live_view")
        work = tempfile.mkdtemp(prefix="atom_live_view_")
        try:
            self._run(work)
        finally:
            shutil.rmtree(work, ignore_errors=True)

    def _run(self, work):
        paths = make_dataset(os.path.join(work, "d"), 6, seed=0, labels="perfect", side_files=False)
        lock, frames, markers = threading.Lock(), {}, []

        def on_tf(msg):
            with lock:
                for t in msg.transforms:
                    if t.child_frame_id.startswith("calibrated/"):
                        frames.setdefault(t.child_frame_id, []).append((time.time(), t))
        rospy.Subscriber("/tf", TFMessage, on_tf, queue_size=100)
        rospy.Subscriber("/calibrate/markers", MarkerArray, lambda m: markers.append(m), queue_size=10)
        time.sleep(1.0)
        results = os.path.join(work, "results.json")
        proc = subprocess.run(["rosrun", "atom_rviz_calibration", "calibrate", "-json", paths["dataset"], "-rv",
                               "-rf", results], capture_output=True, text=True, timeout=150)
        self.assertIn(proc.returncode, (0, 3), proc.stderr)
        res = json.load(open(results))
        written = os.path.getmtime(results)
        with lock:
            seen = dict(frames)
        for s, r in res["sensors"].items():
            tf = r["transform"]
            child = "calibrated/" + tf["child"]
            self.assertIn(child, seen, f"no frame {child} on /tf")
            last = seen[child][-1][1]
            self.assertEqual(last.header.frame_id, tf["parent"])
            tr, ro = last.transform.translation, last.transform.rotation
            for a, b in zip((tr.x, tr.y, tr.z, ro.x, ro.y, ro.z, ro.w), tf["trans"] + tf["quat"]):
                self.assertAlmostEqual(a, b, delta=1e-6)
            self.assertGreater(seen[child][-1][0] - written, 1.5, "the final estimate must stay ~2 s")
        self.assertTrue(markers, "nothing on /calibrate/markers")
        texts = {m.text for a in markers for m in a.markers if m.text}
        self.assertTrue(any(s in t for s in res["sensors"] for t in texts), texts)


if __name__ == "__main__":
    rostest.rosrun("atom_rviz_calibration", "calibrate_live_view", TestLiveView, sys.argv)
