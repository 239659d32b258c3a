"""Message <-> numpy conversions at the ROS edge (Image, PointCloud2, LaserScan, TransformStamped).

No cv_bridge: plain numpy views of the message buffers, so the nodes work with Debian's numpy
whatever cv_bridge was built against.
"""
import numpy as np
from geometry_msgs.msg import TransformStamped
from sensor_msgs.msg import Image, PointCloud2, PointField

_IMAGE_DTYPES = {
    "bgr8": (np.uint8, 3), "rgb8": (np.uint8, 3), "bgra8": (np.uint8, 4), "rgba8": (np.uint8, 4),
    "mono8": (np.uint8, 1), "8UC1": (np.uint8, 1), "8UC3": (np.uint8, 3), "mono16": (np.uint16, 1),
    "16UC1": (np.uint16, 1), "32FC1": (np.float32, 1),
}
_PF_DTYPES = {PointField.INT8: "i1", PointField.UINT8: "u1", PointField.INT16: "i2", PointField.UINT16: "u2",
              PointField.INT32: "i4", PointField.UINT32: "u4", PointField.FLOAT32: "f4", PointField.FLOAT64: "f8"}
_PF_FROM_KIND = {("f", 4): PointField.FLOAT32, ("f", 8): PointField.FLOAT64, ("u", 2): PointField.UINT16,
                 ("u", 1): PointField.UINT8, ("i", 4): PointField.INT32, ("u", 4): PointField.UINT32,
                 ("i", 2): PointField.INT16, ("i", 1): PointField.INT8}


class ConversionError(ValueError):
    """A message whose layout this package does not understand."""


def stamp_to_sec(stamp):
    """A rospy Time / genpy stamp -> float seconds."""
    return stamp.secs + stamp.nsecs * 1e-9


def header_to_dict(header):
    """``{"stamp": {"secs", "nsecs"}, "frame_id"}`` as dataset.json stores it."""
    return {"stamp": {"secs": int(header.stamp.secs), "nsecs": int(header.stamp.nsecs)}, "frame_id": header.frame_id}


def image_to_numpy(msg):
    """Image -> ndarray (h, w) or (h, w, c); colour images returned as BGR (OpenCV order).

    Raises
    ------
    ConversionError
        For an unsupported encoding or a buffer of the wrong size.
    """
    if msg.encoding not in _IMAGE_DTYPES:
        raise ConversionError(f"image encoding '{msg.encoding}' is not supported "
                              f"(supported: {', '.join(_IMAGE_DTYPES)})")
    dtype, ch = _IMAGE_DTYPES[msg.encoding]
    dt = np.dtype(dtype).newbyteorder(">" if msg.is_bigendian else "<")
    row = msg.width * ch * dt.itemsize
    if msg.step < row or len(msg.data) < msg.step * msg.height:
        raise ConversionError(f"image buffer too small: {len(msg.data)} bytes for {msg.height}x{msg.width} "
                              f"{msg.encoding} (step {msg.step})")
    buf = np.frombuffer(msg.data, dtype=np.uint8, count=msg.step * msg.height).reshape(msg.height, msg.step)
    img = buf[:, :row].copy().view(dt).reshape(msg.height, msg.width, ch) if ch > 1 else \
        buf[:, :row].copy().view(dt).reshape(msg.height, msg.width)
    if msg.encoding in ("rgb8", "rgba8"):
        img = img[..., [2, 1, 0] + ([3] if ch == 4 else [])].copy()
    return img.astype(dt.newbyteorder("="), copy=False)


def numpy_to_image(img, encoding="bgr8", header=None):
    """ndarray (h, w[, c]) -> Image with ``encoding``."""
    img = np.ascontiguousarray(img)
    msg = Image()
    if header is not None:
        msg.header = header
    msg.height, msg.width = img.shape[:2]
    msg.encoding = encoding
    msg.is_bigendian = 0
    msg.step = int(img.strides[0])
    msg.data = img.tobytes()
    return msg


def cloud_dtype(msg):
    """Structured numpy dtype of a PointCloud2's points (with padding to ``point_step``)."""
    names, formats, offsets = [], [], []
    for f in msg.fields:
        if f.datatype not in _PF_DTYPES:
            raise ConversionError(f"PointCloud2 field '{f.name}' has unknown datatype {f.datatype}")
        names.append(f.name)
        formats.append((">" if msg.is_bigendian else "<") + _PF_DTYPES[f.datatype] +
                       ("" if f.count <= 1 else str(f.count)))
        offsets.append(f.offset)
    return np.dtype({"names": names, "formats": formats, "offsets": offsets, "itemsize": msg.point_step})


def cloud_to_numpy(msg):
    """PointCloud2 -> structured ndarray, shape (height * width,), one record per point.

    Raises
    ------
    ConversionError
        If the buffer is smaller than the header says, or a field type is unknown.
    """
    n = msg.width * msg.height
    if len(msg.data) < n * msg.point_step:
        raise ConversionError(f"PointCloud2 buffer has {len(msg.data)} bytes, expected {n * msg.point_step}")
    dt = cloud_dtype(msg)
    if msg.height > 1 and msg.row_step != msg.width * msg.point_step:
        rows = np.frombuffer(msg.data, np.uint8).reshape(msg.height, msg.row_step)[:, :msg.width * msg.point_step]
        return np.ascontiguousarray(rows).view(dt).reshape(-1)
    return np.frombuffer(msg.data, dtype=dt, count=n)


def cloud_xyz_rings(msg):
    """PointCloud2 -> (points (n, 3) float64 metres, rings (n,) int or None)."""
    arr = cloud_to_numpy(msg)
    for k in "xyz":
        if k not in arr.dtype.names:
            raise ConversionError(f"PointCloud2 has no '{k}' field (fields: {', '.join(arr.dtype.names)})")
    pts = np.column_stack([arr["x"], arr["y"], arr["z"]]).astype(float)
    rings = arr["ring"].astype(int) if "ring" in arr.dtype.names else None
    return pts, rings


def numpy_to_cloud(points, header=None, extra=None):
    """points (n, 3) metres (+ ``extra`` {name: (n,) array}) -> dense PointCloud2 (float32 xyz)."""
    points = np.asarray(points, dtype=np.float32).reshape(-1, 3)
    cols = [("x", points[:, 0]), ("y", points[:, 1]), ("z", points[:, 2])] + list((extra or {}).items())
    dt = np.dtype([(name, np.asarray(v).dtype) for name, v in cols])
    rec = np.empty(len(points), dtype=dt)
    for name, v in cols:
        rec[name] = v
    msg = PointCloud2()
    if header is not None:
        msg.header = header
    msg.height, msg.width = 1, len(points)
    msg.fields = [PointField(name=name, offset=dt.fields[name][1],
                             datatype=_PF_FROM_KIND[(dt.fields[name][0].kind, dt.fields[name][0].itemsize)], count=1)
                  for name in dt.names]
    msg.is_bigendian, msg.point_step = False, dt.itemsize
    msg.row_step, msg.is_dense = dt.itemsize * len(points), True
    msg.data = rec.tobytes()
    return msg


def scan_to_numpy(msg):
    """LaserScan -> (ranges (n,) float64 metres, angle_min rad, angle_increment rad)."""
    return np.asarray(msg.ranges, dtype=float), float(msg.angle_min), float(msg.angle_increment)


def scan_to_dict(msg):
    """LaserScan -> the dataset's inline dict (ATOM stores LaserScans inline)."""
    return {"header": header_to_dict(msg.header), "angle_min": msg.angle_min, "angle_max": msg.angle_max,
            "angle_increment": msg.angle_increment, "time_increment": msg.time_increment,
            "scan_time": msg.scan_time, "range_min": msg.range_min, "range_max": msg.range_max,
            "ranges": [float(r) for r in msg.ranges], "intensities": [float(i) for i in msg.intensities]}


def camera_info_to_dict(msg):
    """CameraInfo -> the dataset's ``camera_info`` dict."""
    return {"header": header_to_dict(msg.header), "height": msg.height, "width": msg.width,
            "distortion_model": msg.distortion_model, "D": list(msg.D), "K": list(msg.K), "R": list(msg.R),
            "P": list(msg.P)}


def transform_to_trans_quat(msg):
    """TransformStamped (or Transform) -> (trans (3,) metres, quat (4,) [x, y, z, w])."""
    tr = msg.transform if hasattr(msg, "transform") else msg
    return (np.array([tr.translation.x, tr.translation.y, tr.translation.z]),
            np.array([tr.rotation.x, tr.rotation.y, tr.rotation.z, tr.rotation.w]))


def trans_quat_to_transform(parent, child, trans, quat, stamp=None):
    """(parent, child, trans (3,), quat (4,)) -> TransformStamped."""
    msg = TransformStamped()
    if stamp is not None:
        msg.header.stamp = stamp
    msg.header.frame_id, msg.child_frame_id = parent, child
    t = msg.transform.translation
    t.x, t.y, t.z = (float(v) for v in trans)
    r = msg.transform.rotation
    r.x, r.y, r.z, r.w = (float(v) for v in quat)
    return msg


def pose_to_trans_quat(pose):
    """geometry_msgs/Pose -> (trans (3,), quat (4,) [x, y, z, w]), no validation."""
    return (np.array([pose.position.x, pose.position.y, pose.position.z]),
            np.array([pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w]))


def trans_quat_to_pose(pose, trans, quat):
    """Fill geometry_msgs/Pose ``pose`` in place from trans (3,) and quat (4,); returns it."""
    pose.position.x, pose.position.y, pose.position.z = (float(v) for v in trans)
    pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w = (float(v) for v in quat)
    return pose

