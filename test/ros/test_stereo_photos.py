#!/usr/bin/env python3
"""rostest: OpenCV's sample stereo photographs through bag -> collect_data -> save_collection -> calibrate.

Intrinsics: cv2.calibrateCamera per camera on OpenCV's own corners (findChessboardCorners +
cornerSubPix with a 5 px half-window: the sample's 11 px one spans a whole 22-36 px square here
and runs off by up to 6 px at the border), written into the bag's CameraInfo. Reference: cv2.stereoCalibrate on the
corners collect_data saved, with those intrinsics fixed (and, for ``-oi``, free from them), after
checking that every saved corner is OpenCV's corner of the same id (within 0.5 px, a wrong id being
a square, >= 20 px, away; OpenCV's order made alike in both cameras of a pair by rows, the rig being
side by side). Bars: baseline, direction and
rotation of the right camera within 2 sigma (calibrate's own sigma) of the reference. All 13 pairs
saved (each while its pair plays, within 1.9 s) and used.
"""
import json
import os
import shutil
import subprocess
import sys
import threading
import time
import unittest

import cv2
import numpy as np
import rosbag
import rospy
import rostest
from sensor_msgs.msg import CameraInfo, Image
from std_msgs.msg import Header, String

from atom_rviz_calibration.geometry import matrix_from_quat, rotation_angle
from atom_rviz_calibration.msg import CollectReadiness
from atom_rviz_calibration.srv import SaveCollection

PAIRS = [1, 2, 3, 4, 5, 6, 7, 8, 9, 11, 12, 13, 14]
NX, NY, SIZE = 9, 6, 0.025
HOLD, RATE, START = 2.2, 5.0, 1000.0  # s per pair, Hz, first stamp (s)
CAMS = {"left": "left_camera", "right": "right_camera"}
OBJ = np.array([[ix * SIZE, iy * SIZE, 0.0] for iy in range(NY) for ix in range(NX)], np.float32)
CRIT = (cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 100, 1e-9)


def opencv_corners(img):
    ok, c = cv2.findChessboardCorners(img, (NX, NY), cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE)
    assert ok
    crit = (cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 30, 0.01)
    return cv2.cornerSubPix(img, c, (5, 5), (-1, -1), crit).reshape(-1, 2).astype(np.float32)


def photos_and_corners(folder):
    """``{pair: {side: (image, OpenCV corners (54, 2))}}`` with the right order matching the left's."""
    out = {}
    for k in PAIRS:
        out[k] = {}
        for side in CAMS:
            img = cv2.imread(os.path.join(folder, f"{side}{k:02d}.jpg"), cv2.IMREAD_GRAYSCALE)
            out[k][side] = (img, opencv_corners(img))
        yl, yr = out[k]["left"][1][:, 1], out[k]["right"][1][:, 1]
        if np.median(np.abs(yl - yr[::-1])) < np.median(np.abs(yl - yr)):
            out[k]["right"] = (out[k]["right"][0], out[k]["right"][1][::-1].copy())
    return out


def write_bag(path, photos, intrinsics):
    """Each pair held HOLD s at RATE Hz, both cameras stamped alike; /stereo_test/pair names it."""
    periods = {}
    with rosbag.Bag(path, "w") as bag:
        for i, k in enumerate(PAIRS):
            t0 = START + i * HOLD
            periods[k] = (t0, t0 + HOLD)
            for j in range(int(round(HOLD * RATE))):
                stamp = rospy.Time.from_sec(t0 + j / RATE)
                bag.write("/stereo_test/pair", String(data=str(k)), stamp)
                for side, frame in CAMS.items():
                    img = photos[k][side][0]
                    h = Header(stamp=stamp, frame_id=frame)
                    bag.write(f"/{side}/image_raw", Image(header=h, height=img.shape[0], width=img.shape[1],
                                                          encoding="mono8", is_bigendian=0, step=img.shape[1],
                                                          data=img.tobytes()), stamp)
                    K, D = intrinsics[side]
                    P = np.hstack([K, np.zeros((3, 1))])
                    bag.write(f"/{side}/camera_info", CameraInfo(
                        header=h, height=img.shape[0], width=img.shape[1], distortion_model="plumb_bob",
                        D=D.ravel().tolist(), K=K.ravel().tolist(), R=np.eye(3).ravel().tolist(),
                        P=P.ravel().tolist()), stamp)
    return periods


def left_to_right(R, T):
    """OpenCV's stereo (R, T) (x_right = R x_left + T) as the right camera's pose in the left's frame."""
    M = np.eye(4)
    M[:3, :3], M[:3, 3] = R.T, (-R.T @ T).ravel()
    return M


def figures(M):
    """``(baseline m, unit direction (3,), rotation angle deg)`` of a pose (4, 4)."""
    t = M[:3, 3]
    return np.linalg.norm(t), t / np.linalg.norm(t), np.rad2deg(rotation_angle(M[:3, :3]))


class TestStereoPhotos(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_stereo_photos")
        cls.out = rospy.get_param("~output")
        os.makedirs(cls.out, exist_ok=True)
        cls.photos = photos_and_corners(rospy.get_param("~photos"))
        cls.intrinsics = {}
        for side in CAMS:
            _, K, D, _, _ = cv2.calibrateCamera([OBJ] * len(PAIRS), [cls.photos[k][side][1] for k in PAIRS],
                                                (640, 480), None, None)
            cls.intrinsics[side] = (K, D.ravel())
        cls.bag = os.path.join(cls.out, "stereo.bag")
        cls.periods = write_bag(cls.bag, cls.photos, cls.intrinsics)
        cls.pairs_seen, cls.lock = {}, threading.Lock()
        rospy.Subscriber("/stereo_test/pair", String, cls._on_pair, queue_size=20)
        rospy.wait_for_service("/collect_data/save_collection", timeout=60)
        rospy.wait_for_service("/set_initial_estimate/right_camera/get_sensor_interactive_marker", timeout=60)
        cls.player = subprocess.Popen(["rosbag", "play", "--clock", "-d", "1", "-q", cls.bag],
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        cls.answers = {}

    @classmethod
    def _on_pair(cls, msg):
        with cls.lock:
            cls.pairs_seen.setdefault(int(msg.data), time.monotonic())

    @classmethod
    def tearDownClass(cls):
        if cls.player.poll() is None:
            cls.player.terminate()
            cls.player.wait(10)
        if cls.out.startswith("/tmp/atom_stereo_"):
            shutil.rmtree(cls.out, ignore_errors=True)

    def calibrate(self, *flags):
        ds = os.path.join(self.out, "dataset", "dataset.json")
        res = os.path.join(self.out, f"results{''.join(flags)}.json")
        env = dict(os.environ, ROS_MASTER_URI="http://localhost:1")  # no progress topic: a file only
        proc = subprocess.run(["rosrun", "atom_rviz_calibration", "calibrate", "-json", ds, "-rf", res, *flags],
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=240, env=env)
        self.assertTrue(os.path.isfile(res), proc.stdout)
        with open(res) as f:
            return json.load(f), proc.stdout

    def reference(self, free, pts=None):
        """cv2.stereoCalibrate on the saved corners (or ``pts`` {side: [(54, 2)]}): (pose (4, 4), per-point RMS px)."""
        if pts is None:
            with open(os.path.join(self.out, "dataset", "dataset.json")) as f:
                d = json.load(f)
            pts = {side: [] for side in CAMS}
            for key in sorted(d["collections"]):
                for side, sensor in CAMS.items():
                    idxs = d["collections"][key]["labels"]["pattern_1"][sensor]["idxs"]
                    pts[side].append(np.array([[p["x"], p["y"]] for p in idxs], np.float32))
        (Kl, Dl), (Kr, Dr) = self.intrinsics["left"], self.intrinsics["right"]
        flags = cv2.CALIB_USE_INTRINSIC_GUESS if free else cv2.CALIB_FIX_INTRINSIC
        rms, _, _, _, _, R, T, _, _ = cv2.stereoCalibrate([OBJ] * len(pts["left"]), pts["left"], pts["right"],
                                                          Kl.copy(), Dl.copy(), Kr.copy(), Dr.copy(), (640, 480),
                                                          flags=flags, criteria=CRIT)
        return left_to_right(R, T), rms

    def compare(self, res, free):
        s = res["sensors"]["right_camera"]
        ours = np.eye(4)
        ours[:3, :3], ours[:3, 3] = matrix_from_quat(s["transform"]["quat"]), s["transform"]["trans"]
        ref, ref_rms = self.reference(free)
        (b, u, a), (rb, ru, ra) = figures(ours), figures(ref)
        sig_t, sig_r = s["sigma_translation_mm"], s["sigma_rotation_deg"]
        d_t = np.linalg.norm(ours[:3, 3] - ref[:3, 3]) * 1e3
        d_r = np.rad2deg(rotation_angle(ours[:3, :3].T @ ref[:3, :3]))
        d_dir = np.rad2deg(np.arccos(np.clip(u @ ru, -1, 1)))
        own, own_rms = self.reference(free, {side: [self.photos[k][side][1] for k in PAIRS] for side in CAMS})
        ob, _, oa = figures(own)
        print(f"\n{'-oi' if free else 'fixed intrinsics'}: ours baseline {b * 1e3:.4f} mm, rotation {a:.5f} deg, "
              f"direction {np.round(u, 5).tolist()}; OpenCV on the same corners {rb * 1e3:.4f} mm, {ra:.5f} deg, "
              f"{np.round(ru, 5).tolist()} (per-point RMS {ref_rms:.4f} px); differences: position {d_t * 1e3:.2f} um, "
              f"direction {d_dir:.1e} deg, rotation {d_r:.1e} deg; sigma {sig_t:.4f} mm / {sig_r:.5f} deg. "
              f"(OpenCV on its own corners: {ob * 1e3:.3f} mm, {oa:.4f} deg, per-point RMS "
              f"{own_rms:.4f} px)", flush=True)
        self.assertLessEqual(d_t, 2 * sig_t)
        self.assertLessEqual(abs(b - rb) * 1e3, 2 * sig_t)
        self.assertLessEqual(np.deg2rad(d_dir) * b * 1e3, 2 * sig_t)  # the direction's sideways shift
        self.assertLessEqual(d_r, 2 * sig_r)
        # OpenCV's RMS is per point over both cameras; calibrate's "rms" is per coordinate
        per_point = [res["sensors"][c].get("rms_per_point") or np.sqrt(2) * res["sensors"][c]["rms"] for c in CAMS.values()]
        self.assertAlmostEqual(np.sqrt(np.mean(np.square(per_point))), ref_rms, delta=0.01 * ref_rms)
        return ref_rms

    def test_1_every_pair_is_saved_while_it_plays(self):
        save = rospy.ServiceProxy("/collect_data/save_collection", SaveCollection)
        for k in PAIRS:
            deadline = time.monotonic() + 60
            while k not in self.pairs_seen and time.monotonic() < deadline:
                time.sleep(0.02)
            self.assertIn(k, self.pairs_seen, f"pair {k} never played")
            first = self.pairs_seen[k]
            time.sleep(max(0.0, first + 0.9 - time.monotonic()))
            while True:
                r = save()
                if r.success or time.monotonic() > first + 1.9:
                    break
                time.sleep(0.1)
            self.assertTrue(r.success, f"pair {k}: {r.message}")
            self.assertIn("left_camera: 54 corners, right_camera: 54 corners", r.message)
            stamp = float(r.message.split(" at t = ")[1].split(" s")[0])
            t0, t1 = self.periods[k]
            self.assertTrue(t0 + 0.5 <= stamp < t1, (k, stamp, self.periods[k]))  # a still frame of this pair
            self.answers[k] = r.message

    def test_2_saved_corners_are_opencvs_with_the_same_ids(self):
        with open(os.path.join(self.out, "dataset", "dataset.json")) as f:
            d = json.load(f)
        self.assertEqual(len(d["collections"]), len(PAIRS))
        for k, key in zip(PAIRS, sorted(d["collections"])):
            labels = d["collections"][key]["labels"]["pattern_1"]
            ours = {side: np.array([[p["x"], p["y"]] for p in labels[sensor]["idxs"]]) for side, sensor in CAMS.items()}
            cv = {side: self.photos[k][side][1] for side in CAMS}
            if np.linalg.norm(ours["left"][0] - cv["left"][-1]) < np.linalg.norm(ours["left"][0] - cv["left"][0]):
                cv = {side: c[::-1] for side, c in cv.items()}  # our ids run the other way round: in both
            for side, sensor in CAMS.items():
                self.assertEqual([p["id"] for p in labels[sensor]["idxs"]], list(range(NX * NY)))
                err = np.linalg.norm(ours[side] - cv[side], axis=1)
                self.assertLess(err.max(), 0.5, (k, side, err.max()))

    def test_3_calibrate_matches_stereo_calibrate_with_fixed_intrinsics(self):
        res, text = self.calibrate()
        self.assertIn(res["status"].split(":")[0], ("converged",), text)
        self.assertEqual(len(res["collections"]), len(PAIRS), res.get("dropped_collections"))
        self.assertFalse(res.get("dropped_collections"))
        self.compare(res, free=False)

    def test_4_calibrate_oi_matches_stereo_calibrate_with_free_intrinsics(self):
        res, text = self.calibrate("-oi")
        self.assertIn(res["status"].split(":")[0], ("converged",), text)
        self.assertEqual(len(res["collections"]), len(PAIRS))
        self.compare(res, free=True)

    def test_5_a_stopped_bag_hangs_nothing(self):
        self.player.wait(60)  # the bag has ended: the clock stands still
        seen = []
        sub = rospy.Subscriber("/collect_data/readiness", CollectReadiness, lambda m: seen.append(time.monotonic()))
        time.sleep(2.0)
        sub.unregister()
        self.assertGreaterEqual(len(seen), 5, "the readiness stopped with the clock")
        tic = time.monotonic()
        r = rospy.ServiceProxy("/collect_data/save_collection", SaveCollection)()
        self.assertLess(time.monotonic() - tic, 2.0, r.message)  # within the panel's 2 s: wait for news, TF
        self.assertTrue(r.success or r.message.startswith("not saved: "), r.message)


if __name__ == "__main__":
    rostest.rosrun("atom_rviz_calibration", "stereo_photos", TestStereoPhotos, sys.argv)
