"""Tests for nodes/ros_conversions.py: message <-> numpy round trips (genpy messages, no rospy)."""
import os
import subprocess
import sys

import numpy as np
import pytest

rc = pytest.importorskip("atom_rviz_calibration.nodes.ros_conversions")
from sensor_msgs.msg import Image, LaserScan  # noqa: E402

RNG = np.random.default_rng(5)


def test_no_rospy_import():
    code = "import sys, atom_rviz_calibration.nodes.ros_conversions; print('rospy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path)))
    assert out.stdout.strip() == "False", out.stderr


@pytest.mark.parametrize("enc,shape,dtype", [("bgr8", (4, 5, 3), np.uint8), ("mono8", (4, 5), np.uint8),
                                             ("16UC1", (3, 2), np.uint16), ("32FC1", (3, 2), np.float32)])
def test_image_round_trip(enc, shape, dtype):
    img = (RNG.uniform(0, 200, size=shape)).astype(dtype)
    back = rc.image_to_numpy(rc.numpy_to_image(img, enc))
    assert back.dtype == dtype and np.array_equal(back, img)


def test_rgb8_becomes_bgr_and_padded_rows_are_handled():
    rgb = RNG.integers(0, 255, size=(3, 4, 3), dtype=np.uint8)
    msg = Image(height=3, width=4, encoding="rgb8", step=16)
    msg.data = np.concatenate([rgb.reshape(3, 12), np.zeros((3, 4), np.uint8)], axis=1).tobytes()
    assert np.array_equal(rc.image_to_numpy(msg), rgb[..., ::-1])


def test_bad_images_raise_typed_errors():
    with pytest.raises(rc.ConversionError, match="encoding 'yuv422'"):
        rc.image_to_numpy(Image(height=1, width=1, encoding="yuv422", step=2, data=b"\0\0"))
    with pytest.raises(rc.ConversionError, match="too small"):
        rc.image_to_numpy(Image(height=2, width=2, encoding="mono8", step=2, data=b"\0\0"))


def test_cloud_round_trip_keeps_fields():
    pts = RNG.normal(size=(50, 3)).astype(np.float32)
    ring = RNG.integers(0, 16, size=50).astype(np.uint16)
    msg = rc.numpy_to_cloud(pts, extra={"intensity": np.ones(50, np.float32), "ring": ring})
    arr = rc.cloud_to_numpy(msg)
    assert arr.dtype.names == ("x", "y", "z", "intensity", "ring")
    xyz, rings = rc.cloud_xyz_rings(msg)
    assert np.allclose(xyz, pts) and np.array_equal(rings, ring)
    msg.data = msg.data[:-1]
    with pytest.raises(rc.ConversionError, match="buffer"):
        rc.cloud_to_numpy(msg)


def test_scan_and_transform_conversions():
    scan = LaserScan(angle_min=-1.0, angle_max=1.0, angle_increment=0.5, range_max=10.0,
                     ranges=[1.0, float("inf"), 2.0, 3.0, 4.0])
    r, a0, da = rc.scan_to_numpy(scan)
    assert a0 == -1.0 and da == 0.5 and np.isinf(r[1])
    assert rc.scan_to_dict(scan)["ranges"][2] == 2.0
    t, q = [1.0, 2.0, 3.0], [0.0, 0.0, np.sqrt(0.5), np.sqrt(0.5)]
    tt, qq = rc.transform_to_trans_quat(rc.trans_quat_to_transform("a", "b", t, q))
    assert np.allclose(tt, t) and np.allclose(qq, q)
