#!/usr/bin/env python3
"""rostest: a collect_data killed mid-save loses nothing it acknowledged; a restart keeps it all, also
on a 1 000-collection dataset; get_summary and /collect_data/revision follow every save."""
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

from std_msgs.msg import Int64

from atom_rviz_calibration.dataset import load_dataset
from atom_rviz_calibration.srv import DeleteCollection, GetDataset, GetSummary, SaveCollection
from atom_rviz_calibration.testing.bulk import bulk_dataset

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


def latest_revision(timeout=30.0):
    """The latched /collect_data/revision of the node now running."""
    return rospy.wait_for_message(f"/{NODE}/revision", Int64, timeout=timeout).data


class TestRestart(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_backend_restart")

    def test_sigkill_mid_save_then_restart(self):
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
                r = wait_saved(save)  # (a loaded machine may refuse one: messages too far apart)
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
                rospy.wait_for_service(f"/{NODE}/get_summary", timeout=60)  # the last service it offers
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

    def test_sigkill_at_1000_collections(self):
        """The same against a 1 000-collection dataset (~30 MB of labels): kills at several points into
        a save; the summary answers from memory and the revision follows each save and delete."""
        config, out = rospy.get_param("~config"), rospy.get_param("~output") + "_big"
        bulk_dataset(out, 1000)
        node = start_node(config, out)
        try:
            rospy.wait_for_service(f"/{NODE}/get_summary", timeout=90)
            save = rospy.ServiceProxy(f"/{NODE}/save_collection", SaveCollection)
            summary = rospy.ServiceProxy(f"/{NODE}/get_summary", GetSummary)
            first = summary(0)
            self.assertTrue(first.success and first.full, first.message)
            self.assertEqual(first.n_collections, 1000)
            self.assertEqual(len(json.loads(first.rows_json)), 1000)
            self.assertEqual(latest_revision(), first.revision)
            r = wait_saved(save)
            self.assertTrue(r.success, r.message)
            key = r.message.split()[2]
            self.assertEqual(key, "1000")
            self.assertEqual(latest_revision(), first.revision + 1)
            since = summary(first.revision)
            self.assertFalse(since.full)
            self.assertEqual([row["key"] for row in json.loads(since.rows_json)], ["1000"])
            delete = rospy.ServiceProxy(f"/{NODE}/delete_collection", DeleteCollection)
            self.assertTrue(delete("500").success)
            self.assertEqual(list(summary(first.revision + 1).removed), ["500"])
            self.assertEqual(latest_revision(), first.revision + 2)
            acked = {f"{i:03d}" for i in range(1000)} - {"500"} | {key}
            for delay in (0.02, 0.1, 0.3):
                r = wait_saved(save)
                self.assertTrue(r.success, r.message)
                acked.add(r.message.split()[2])
                t = threading.Thread(target=lambda: self._try(save), daemon=True)
                t.start()
                time.sleep(delay)
                node.send_signal(signal.SIGKILL)
                node.wait()
                d = load_dataset(os.path.join(out, "dataset.json"), check_files=True)
                self.assertTrue(acked <= set(d["collections"]), sorted(acked - set(d["collections"])))
                self.assertNotIn("500", d["collections"])
                acked = set(d["collections"])
                node = start_node(config, out)
                rospy.wait_for_service(f"/{NODE}/get_summary", timeout=90)
                summary = rospy.ServiceProxy(f"/{NODE}/get_summary", GetSummary)
                save = rospy.ServiceProxy(f"/{NODE}/save_collection", SaveCollection)
                self.assertEqual({row["key"] for row in json.loads(summary(0).rows_json)}, acked)
        finally:
            if node.poll() is None:
                node.send_signal(signal.SIGINT)
                try:
                    node.wait(30)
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
