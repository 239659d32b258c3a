#!/usr/bin/env python3
"""A sensor stream at real sizes for collect_data (the soak benchmark and the short soak rostest).

Publishes, on the wall clock, a still ChArUco board seen by: ``cam_hd`` (1920x1080 bgr8),
``cam_4k`` (3840x2160 bgr8), ``lidar`` (128 x 2048 points, 32 bytes a point) and ``depth``
(1280x720 16UC1), each with its CameraInfo where it has one, and the static TF of the robot
in :func:`write_setup`. Frames are rendered once (atom_rviz_calibration.testing.sizes, three noise
draws each) and sent again with new stamps. Every second ``~published`` (std_msgs/String, JSON
``{sensor: messages published}``) says how many went out.

Parameters: ``~sensors`` (comma list of ``name:Hz``, default ``cam_hd:30,cam_4k:10,lidar:10,depth:30``).
Run as a node: ``real_size_stream.py _sensors:=cam_hd:30,lidar:10``. ``real_size_stream.py --setup
FOLDER SENSORS`` writes the matching description and config for collect_data (:func:`write_setup`)
and prints the config's path.
"""
import json
import os
import sys
import threading
import time

import numpy as np

#: name -> (modality, topic, optical frame)
SENSORS = {"cam_hd": ("rgb", "/cam_hd/image_raw", "cam_hd_optical"),
           "cam_4k": ("rgb", "/cam_4k/image_raw", "cam_4k_optical"),
           "lidar": ("lidar3d", "/lidar/points", "lidar_link"),
           "depth": ("depth", "/depth/image_raw", "depth_optical")}
DEFAULT = "cam_hd:30,cam_4k:10,lidar:10,depth:30"
_OPTICAL_RPY = "-1.5707963 0 -1.5707963"


def parse_sensors(text):
    """``"cam_hd:30,lidar:10"`` -> ``{"cam_hd": 30.0, "lidar": 10.0}``."""
    out = {}
    for part in filter(None, (p.strip() for p in text.split(","))):
        name, _, hz = part.partition(":")
        if name not in SENSORS or not hz:
            raise ValueError(f"sensors: expected name:Hz with a name in {', '.join(SENSORS)}, got {part!r}")
        out[name] = float(hz)
    return out


def urdf_text():
    """The robot: ``world -> base_link`` and one atomic joint per sensor, co-located sensors
    looking along ``base_link``'s x axis (their optical frames z forward)."""
    lines = ['<?xml version="1.0"?>', '<robot name="real_size_rig">', '  <link name="world"/>',
             '  <link name="base_link"/>',
             '  <joint name="world_to_base" type="fixed"><parent link="world"/><child link="base_link"/>'
             '<origin xyz="0 0 1" rpy="0 0 0"/></joint>']
    for s, (modality, _, optical) in SENSORS.items():
        link = optical if modality == "lidar3d" else f"{s}_link"
        lines += [f'  <link name="{link}"/>',
                  f'  <joint name="{s}_joint" type="fixed"><parent link="base_link"/><child link="{link}"/>'
                  '<origin xyz="0 0 0" rpy="0 0 0"/></joint>']
        if modality != "lidar3d":
            lines += [f'  <link name="{optical}"/>',
                      f'  <joint name="{s}_optical_joint" type="fixed"><parent link="{link}"/><child link="{optical}"/>'
                      f'<origin xyz="0 0 0" rpy="{_OPTICAL_RPY}"/></joint>']
    return "\n".join(lines + ["</robot>", ""])


def write_setup(folder, sensors):
    """Write ``rig.urdf`` and ``config.yml`` (the given sensors) into ``folder``; returns the config path."""
    from atom_rviz_calibration.demo.config import PATTERN_1
    os.makedirs(folder, exist_ok=True)
    urdf = os.path.join(folder, "rig.urdf")
    with open(urdf, "w") as f:
        f.write(urdf_text())
    cfg = {"description_file": urdf, "bag_file": "", "world_link": "world", "additional_tfs": {}, "joints": {},
           "anchored_sensor": "", "max_duration_between_msgs": 0.5, "package_name": "atom_rviz_calibration",
           "version": 3.0, "calibration_patterns": {"pattern_1": dict(PATTERN_1)}, "sensors": {}}
    for s in sensors:
        modality, topic, optical = SENSORS[s]
        cfg["sensors"][s] = {"link": optical, "parent_link": "base_link",
                             "child_link": optical if modality == "lidar3d" else f"{s}_link",
                             "topic_name": topic, "modality": modality}
    path = os.path.join(folder, "config.yml")
    with open(path, "w") as f:
        json.dump(cfg, f, indent=2)  # JSON is YAML
    return path


def frames(sensor, n=3):
    """``(messages, camera_info or None)``: ``n`` ROS messages of ``sensor`` (noise draws)."""
    from atom_rviz_calibration.nodes import ros_conversions as rc
    from atom_rviz_calibration.testing import sizes
    from sensor_msgs.msg import CameraInfo
    modality, _, optical = SENSORS[sensor]
    msgs, K, size = [], None, None
    if modality == "rgb":
        size = sizes.CAMERA_SIZES["1080p" if sensor == "cam_hd" else "4k"]
        src = sizes.CameraSource(*size, "charuco")
        K = src.K
        msgs = [rc.numpy_to_image(src.frame(0, rng=np.random.default_rng(k))[0], "bgr8") for k in range(n)]
    elif modality == "depth":
        src = sizes.DepthSource()
        K, size = np.array(src.info["K"]).reshape(3, 3), sizes.DEPTH_SIZE
        msgs = [rc.numpy_to_image(src.frame(np.random.default_rng(k))[0], "16UC1") for k in range(n)]
    else:
        src = sizes.LidarSource()
        for k in range(n):
            cloud, _ = src.sweep(np.random.default_rng(k))
            msgs.append(rc.numpy_to_cloud(np.column_stack([cloud[c] for c in "xyz"]), None,
                                          {c: cloud[c] for c in ("intensity", "t", "ring", "reflectivity", "range")}))
    for m in msgs:
        m.header.frame_id = optical
    if K is None:
        return msgs, None
    info = CameraInfo(width=size[0], height=size[1], distortion_model="plumb_bob", D=[0.0] * 5,
                      K=K.ravel().tolist(), R=[1, 0, 0, 0, 1, 0, 0, 0, 1],
                      P=[K[0, 0], 0, K[0, 2], 0, 0, K[1, 1], K[1, 2], 0, 0, 0, 1, 0])
    info.header.frame_id = optical
    return msgs, info


def _publish(sensor, hz, msgs, info, counts, stop):
    import rospy
    from sensor_msgs.msg import CameraInfo, Image, PointCloud2
    modality, topic, _ = SENSORS[sensor]
    pub = rospy.Publisher(topic, PointCloud2 if modality == "lidar3d" else Image, queue_size=2)
    info_pub = rospy.Publisher(topic.rsplit("/", 1)[0] + "/camera_info", CameraInfo, queue_size=1, latch=True) \
        if info is not None else None
    period, k, t_next = 1.0 / hz, 0, time.monotonic()
    while not stop.is_set() and not rospy.is_shutdown():
        msg = msgs[k % len(msgs)]
        msg.header.stamp = rospy.Time.from_sec(time.time())
        pub.publish(msg)
        if info_pub is not None and k % max(int(hz), 1) == 0:
            info.header.stamp = msg.header.stamp
            info_pub.publish(info)
        k += 1
        counts[sensor] = k
        t_next += period
        time.sleep(max(0.0, t_next - time.monotonic()))
        if time.monotonic() - t_next > 1.0:  # far behind (a busy machine): do not try to catch up
            t_next = time.monotonic()


def _static_tf(sensors):
    import rospy
    import tf2_ros
    from atom_rviz_calibration.geometry import matrix_from_rpy, trans_quat_from_matrix, transform
    from atom_rviz_calibration.nodes import ros_conversions as rc
    now = rospy.Time.now()
    _, q_opt = trans_quat_from_matrix(transform(matrix_from_rpy([float(v) for v in _OPTICAL_RPY.split()])))
    tfs = [rc.trans_quat_to_transform("world", "base_link", [0, 0, 1], [0, 0, 0, 1], now)]
    for s in sensors:
        modality, _, optical = SENSORS[s]
        if modality == "lidar3d":
            tfs.append(rc.trans_quat_to_transform("base_link", optical, [0, 0, 0], [0, 0, 0, 1], now))
        else:
            tfs.append(rc.trans_quat_to_transform("base_link", f"{s}_link", [0, 0, 0], [0, 0, 0, 1], now))
            tfs.append(rc.trans_quat_to_transform(f"{s}_link", optical, [0, 0, 0], list(q_opt), now))
    broadcaster = tf2_ros.StaticTransformBroadcaster()
    broadcaster.sendTransform(tfs)
    return broadcaster


def main():
    if sys.argv[1:2] == ["--setup"]:
        print(write_setup(sys.argv[2], parse_sensors(sys.argv[3])))
        return 0
    import rospy
    from std_msgs.msg import String
    rospy.init_node("real_size_stream")
    rates = parse_sensors(rospy.get_param("~sensors", DEFAULT))
    data = {s: frames(s) for s in rates}
    keep = _static_tf(rates)  # noqa: F841 (the broadcaster must live as long as the node)
    counts, stop = {s: 0 for s in rates}, threading.Event()
    threads = [threading.Thread(target=_publish, args=(s, hz, *data[s], counts, stop), daemon=True)
               for s, hz in rates.items()]
    for t in threads:
        t.start()
    stats = rospy.Publisher("~published", String, queue_size=1, latch=True)
    rospy.loginfo("real_size_stream: publishing %s", ", ".join(f"{s} at {hz:g} Hz" for s, hz in rates.items()))
    while not rospy.is_shutdown():
        stats.publish(String(data=json.dumps(counts)))
        time.sleep(1.0)
    stop.set()


if __name__ == "__main__":
    sys.exit(main())
