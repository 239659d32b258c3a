#!/usr/bin/env python3
"""rostest: a collect_data killed mid-save loses nothing it acknowledged; a restart keeps it all."""
import json
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
import unittest

import rospy
import rostest

from atom_rviz_calibration.dataset import load_dataset
from atom_rviz_calibration.srv import GetDataset, SaveCollection

NODE = "collect_data"


def start_node(config, output):
    return subprocess.Popen(["rosrun", "atom_rviz_calibration", "collect_data", f"__name:={NODE}",
                             f"_config:={config}", f"_output:={output}"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def wait_saved(save, timeout=60.0):
    """Save until it succeeds (every sensor labelled); the response."""
    deadline = time.time() + timeout
    while True:
        r = save()
        if r.success or time.time() > deadline:
            return r
        time.sleep(0.5)


class TestRestart(unittest.TestCase):
    def test_sigkill_mid_save_then_restart(self):
        rospy.init_node("test_backend_restart")
        config, out = rospy.get_param("~config"), rospy.get_param("~output")
        node = start_node(config, out)
        try:
            rospy.wait_for_service(f"/{NODE}/save_collection", timeout=60)
            save = rospy.ServiceProxy(f"/{NODE}/save_collection", SaveCollection)
            acked = []
            r = wait_saved(save)
            self.assertTrue(r.success, r.message)
            acked.append(r.message.split()[2])
            for _ in range(3):
                r = save()
                self.assertTrue(r.success, r.message)
                acked.append(r.message.split()[2])
            # kill it while saves are being made, at several points into a save
            for delay in (0.02, 0.06):
                t = threading.Thread(target=lambda: self._try(save), daemon=True)
                t.start()
                time.sleep(delay)
                node.send_signal(signal.SIGKILL)
                node.wait()
                d = load_dataset(os.path.join(out, "dataset.json"), check_files=True)
                self.assertTrue(set(acked) <= set(d["collections"]), (acked, sorted(d["collections"])))
                acked = sorted(d["collections"])
                node = start_node(config, out)  # restart on the same folder
                rospy.wait_for_service(f"/{NODE}/save_collection", timeout=60)
                save = rospy.ServiceProxy(f"/{NODE}/save_collection", SaveCollection)
                get = rospy.ServiceProxy(f"/{NODE}/get_dataset", GetDataset)
                self.assertEqual(sorted(json.loads(get().dataset_json)["collections"]), acked)
            r = wait_saved(save)
            self.assertTrue(r.success, r.message)
            self.assertEqual(r.message.split()[2], f"{int(acked[-1]) + 1:03d}")  # numbering continues
        finally:
            if node.poll() is None:
                node.send_signal(signal.SIGINT)
                try:
                    node.wait(15)
                except subprocess.TimeoutExpired:
                    node.kill()
            if out.startswith("/tmp/atom_backend_restart_"):
                shutil.rmtree(out, ignore_errors=True)

    @staticmethod
    def _try(save):
        try:
            save()
        except Exception:  # the node died under the call: expected here
            pass


if __name__ == "__main__":
    rostest.rosrun("atom_rviz_calibration", "backend_restart", TestRestart, sys.argv)
