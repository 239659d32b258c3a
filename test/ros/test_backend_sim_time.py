#!/usr/bin/env python3
"""rostest (master up, /use_sim_time true, no /clock): no wait of calibrate depends on ROS time, a
SIGTERM ends it with its best result written, and collect_data's start-up refuses bad output.

Time limits are generous bounds on a hang (the old calibrate never exited), not speed figures.
"""
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import unittest

import rospy
import rostest

from atom_rviz_calibration.demo.maker import make_dataset
from atom_rviz_calibration.msg import OptimizationProgress

HANG = 60.0  # s: far beyond any of these runs; reaching it means a wait on ROS time


def demo(folder, n):
    make_dataset(folder, n_collections=n, seed=2, labels="perfect", pattern_type="chessboard", side_files=False)
    path = os.path.join(folder, "dataset.json")
    with open(path) as f:
        d = json.load(f)
    d["calibration_config"]["anchored_sensor"] = "world_camera"
    with open(path, "w") as f:
        json.dump(d, f)
    return path


def calibrate(*argv, **kw):
    return subprocess.Popen(["rosrun", "atom_rviz_calibration", "calibrate", *argv], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, **kw)


class TestSimTime(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_backend_sim_time")
        cls.tmp = tempfile.mkdtemp(prefix="atom_sim_time_")
        cls.small = demo(os.path.join(cls.tmp, "small"), 6)
        cls.big = demo(os.path.join(cls.tmp, "big"), 150)
        cls.records = []
        cls.sub = rospy.Subscriber("/calibrate/progress", OptimizationProgress, cls.records.append)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_0_sim_time_is_on_and_the_clock_stands_still(self):
        self.assertTrue(rospy.get_param("/use_sim_time"))
        self.assertEqual(rospy.Time.now().to_sec(), 0.0)

    def test_1_calibrate_exits_after_converging(self):
        rf = os.path.join(self.tmp, "small.json")
        del self.records[:]
        proc = calibrate("-json", self.small, "-rf", rf)
        try:
            out, err = proc.communicate(timeout=HANG)
        except subprocess.TimeoutExpired:
            proc.kill()
            self.fail("calibrate did not exit after converging (waiting on ROS time?)")
        self.assertEqual(proc.returncode, 0, err)
        self.assertIn("converged", out)
        self.assertEqual(json.load(open(rf))["status"], "converged")
        deadline = time.time() + 10
        while not any(r.status == "converged" for r in self.records) and time.time() < deadline:
            time.sleep(0.1)
        self.assertTrue(any(r.status == "converged" for r in self.records), [r.status for r in self.records])

    def test_2_sigterm_ends_calibrate_with_its_best_result_written(self):
        rf = os.path.join(self.tmp, "big.json")
        del self.records[:]
        proc = calibrate("-json", self.big, "-rf", rf, "-nig", "0.3", "0.5", "-ss", "1", "-mi", "500")
        deadline = time.time() + HANG
        while not any(r.status == "starting" for r in self.records) and proc.poll() is None \
                and time.time() < deadline:
            time.sleep(0.01)
        # the solve has begun (its first step takes ~0.2 s, convergence ~8 steps): stop it now
        proc.send_signal(signal.SIGTERM)
        try:
            _, err = proc.communicate(timeout=HANG)
        except subprocess.TimeoutExpired:
            proc.kill()
            self.fail("calibrate ignored SIGTERM")
        self.assertEqual(proc.returncode, 130, err)
        res = json.load(open(rf))
        self.assertEqual(res["status"], "stopped")
        # the best iterate so far (the initial guess when the signal beat the first step) is written
        self.assertLessEqual({"hand_camera", "world_camera", "lidar3d", "lidar2d"}, set(res["sensors"]))  # and the RGB-D camera
        self.assertTrue(all(len(s["transform"]["trans"]) == 3 for s in res["sensors"].values()))
        self.assertNotIn("Traceback", err)
        self.assertEqual(self.records[-1].status, "stopped")

    def start_collect_data(self, output, node="collect_data", *params):
        proc = subprocess.Popen(["rosrun", "atom_rviz_calibration", node, f"__name:={node}_start_up",
                                 f"_config:={rospy.get_param('~config')}", f"_output:={output}", *params],
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        try:
            out, _ = proc.communicate(timeout=HANG)
        except subprocess.TimeoutExpired:
            proc.kill()
            self.fail("collect_data did not exit")
        fatal = [line for line in out.splitlines() if "[FATAL]" in line]
        self.assertNotIn("Traceback", out)
        self.assertEqual(proc.returncode, 2, out)
        self.assertEqual(len(fatal), 1, out)
        return fatal[0]

    def test_3_collect_data_refuses_an_unusable_output_folder(self):
        blocker = os.path.join(self.tmp, "a_file")
        open(blocker, "w").write("not a folder")
        for output in (blocker, os.path.join(blocker, "dataset")):
            line = self.start_collect_data(output)
            self.assertIn(f"dataset folder {output} is not a folder", line)

    def test_4_collect_data_refuses_a_damaged_dataset(self):
        output = os.path.join(self.tmp, "damaged")
        os.makedirs(output)
        with open(os.path.join(output, "dataset.json"), "w") as f:
            f.write("[" * 5000 + "]" * 5000)
        line = self.start_collect_data(output)
        self.assertIn("dataset.json: not a dataset: its JSON is nested more than 32 levels deep", line)
        self.assertEqual(open(os.path.join(output, "dataset.json")).read(), "[" * 5000 + "]" * 5000)

    def test_5_bad_parameters_are_named(self):
        line = self.start_collect_data("123")  # a number, not a path
        self.assertIn("parameter ~output: expected a path, got 123", line)
        line = self.start_collect_data(os.path.join(self.tmp, "ie.urdf"), "set_initial_estimate", "_rate:=abc")
        self.assertIn("parameter ~rate: expected a finite number >= 0.1 Hz, got 'abc'", line)
        line = self.start_collect_data(os.path.join(self.tmp, "ie.urdf"), "set_initial_estimate",
                                       "_marker_scale:=-1")
        self.assertIn("parameter ~marker_scale: expected a finite number >= 0.001 m, got -1", line)


if __name__ == "__main__":
    rostest.rosrun("atom_rviz_calibration", "backend_sim_time", TestSimTime, sys.argv)
