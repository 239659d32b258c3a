#!/usr/bin/env python3
"""Stand-in back ends for the panel screenshot tests: just enough of set_initial_estimate,
collect_data (+ data_labeler markers, its readiness and auto-save switch) and calibrate's progress
topic for every tab to show content. Not a test of the real nodes (their own tests do that)."""
import json
import math

import rospy
from std_srvs.srv import SetBool, SetBoolResponse, Trigger, TriggerResponse
from visualization_msgs.msg import InteractiveMarkerPose, InteractiveMarkerUpdate

from atom_rviz_calibration.msg import CollectReadiness, OptimizationProgress, SensorPoses
from panel_fake_views import FakeViews
from atom_rviz_calibration.srv import (DeleteCollection, DeleteCollectionResponse, GetDataset, GetDatasetResponse,
                                       GetSensorInteractiveMarker, GetSensorInteractiveMarkerResponse,
                                       SaveCollection, SaveCollectionResponse, SetSensorInteractiveMarker,
                                       SetSensorInteractiveMarkerResponse)

SENSORS = {"hand_camera": "ee_link", "world_camera": "tripod_top", "lidar3d": "tripod_top", "lidar2d": "base_link"}
MODALITIES = {"hand_camera": "rgb", "world_camera": "rgb", "lidar3d": "lidar3d", "lidar2d": "lidar2d"}
COLLECTIONS = 6
CORNERS = 70  # the demo's ChArUco board: 10 x 7 inner corners

def dataset():
    """Collections 000-005: 002 incomplete (world_camera missed the board), 003 incomplete (lidar3d),
    004 with a partial hand_camera detection; the rest complete."""
    collections = {}
    for c in range(COLLECTIONS):
        lidar_seen = c % 4 != 3
        hand = CORNERS - 18 if c == 4 else CORNERS
        collections["%03d" % c] = {"labels": {"pattern_1": {
            "hand_camera": {"detected": True, "idxs": [{"id": i, "x": 10.0 * i, "y": 5.0} for i in range(hand)]},
            "world_camera": {"detected": c != 2,
                             "idxs": [] if c == 2 else [{"id": i, "x": 1.0, "y": 2.0} for i in range(CORNERS)]},
            "lidar3d": {"detected": lidar_seen, "idxs": list(range(600 + 17 * c)) if lidar_seen else [],
                        "idxs_limit_points": []},
            "lidar2d": {"detected": True, "idxs": list(range(40 + c)), "idxs_limit_points": [0, 39 + c]}}}}
    return json.dumps({"_metadata": {"version": "3.0", "dataset_file": "/tmp/atom_demo/dataset/dataset.json"},
                       "sensors": {s: {"modality": m} for s, m in MODALITIES.items()},
                       "patterns": {"pattern_1": {"corners": [{"id": i, "x": 0.0, "y": 0.0, "z": 0.0}
                                                              for i in range(CORNERS)]}},
                       "collections": collections})


def summary_rows():
    """The same collections as get_summary rows."""
    rows = []
    for key, c in sorted(json.loads(dataset())["collections"].items()):
        states = {}
        for s, label in c["labels"]["pattern_1"].items():
            seen = label["detected"] and bool(label["idxs"])
            partial = seen and MODALITIES[s] == "rgb" and len(label["idxs"]) < CORNERS
            states[s] = "partial" if partial else "detected" if seen else "not_detected"
        rows.append({"key": key, "stamp": 1700000000.0 + 7.5 * int(key), "sensors": states,
                     "complete": all(v != "not_detected" for v in states.values())})
    return rows


def pose(name, frame, x, y, z, yaw=0.0):
    p = InteractiveMarkerPose()
    p.name, p.header.frame_id = name, frame
    p.pose.position.x, p.pose.position.y, p.pose.position.z = x, y, z
    p.pose.orientation.z, p.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
    return p


def main():
    rospy.init_node("panel_fake_backends")
    servers = []
    for s in SENSORS:
        servers.append(rospy.Service("/set_initial_estimate/%s/get_sensor_interactive_marker" % s,
                                     GetSensorInteractiveMarker,
                                     lambda req, s=s: GetSensorInteractiveMarkerResponse(s != "lidar2d", 0.5)))
        servers.append(rospy.Service("/set_initial_estimate/%s/set_sensor_interactive_marker" % s,
                                     SetSensorInteractiveMarker,
                                     lambda req: SetSensorInteractiveMarkerResponse(True, "ok")))
        servers.append(rospy.Service("/set_initial_estimate/%s/reset_pose" % s, Trigger,
                                     lambda req, s=s: TriggerResponse(True, "reset %s to its saved pose (fake)" % s)))
    servers.append(rospy.Service("/set_initial_estimate/save_poses", Trigger,
                                 lambda req: TriggerResponse(False, "fake back end: nothing saved")))
    servers.append(rospy.Service("/set_initial_estimate/reset_all_poses", Trigger,
                                 lambda req: TriggerResponse(True, "reset every sensor to its saved pose (fake)")))
    servers.append(rospy.Service("/collect_data/get_dataset", GetDataset, lambda req: GetDatasetResponse(True, dataset())))
    servers.append(rospy.Service("/collect_data/save_collection", SaveCollection,
                                 lambda req: SaveCollectionResponse(
                                     False, "not saved: lidar2d: moving (board centroid moved 14 mm)")))
    auto = {"on": False}

    def set_auto_save(req):
        auto["on"] = bool(req.data)
        return SetBoolResponse(True, "auto-save on: a collection each time the scene stands still for 2 s"
                               if req.data else "auto-save off")
    servers.append(rospy.Service("/collect_data/set_auto_save", SetBool, set_auto_save))
    readiness = rospy.Publisher("/collect_data/readiness", CollectReadiness, queue_size=1, latch=True)
    views = FakeViews(summary_rows(), lambda c, cam: c == 4 and cam == "hand_camera")  # noqa: F841 (keeps them up)
    servers.append(rospy.Service("/collect_data/delete_collection", DeleteCollection,
                                 lambda req: DeleteCollectionResponse(False, "fake back end: nothing deleted")))
    ie = rospy.Publisher("/set_initial_estimate/update", InteractiveMarkerUpdate, queue_size=10)
    # set_initial_estimate's poses: lidar3d dragged since the last save.
    poses = rospy.Publisher("/set_initial_estimate/poses", SensorPoses, queue_size=1, latch=True)
    sp = SensorPoses(sensors=["hand_camera", "lidar3d", "lidar2d"],
                     parent_links=["ee_link", "tripod_top", "base_link"],
                     child_links=["hand_camera_link", "lidar3d_base_link", "lidar2d_link"],
                     changed_since_save=[False, True, False])
    sp.header.stamp = rospy.Time.now()
    sp.poses = [p.pose for p in (pose("hand_camera", "ee_link", 0.052, -0.013, 0.081, math.radians(12.5)),
                                 pose("lidar3d", "tripod_top", 0.15, 0.2, 0.12), pose("lidar2d", "base_link", 0.3, 0.0, 0.2))]
    poses.publish(sp)
    dl = rospy.Publisher("/data_labeler/update", InteractiveMarkerUpdate, queue_size=10)
    progress = rospy.Publisher("/calibrate/progress", OptimizationProgress, queue_size=100, latch=True)
    it = 0
    k = -1  # iteration of the one replayed run; it starts 2 s after the panel subscribes
    connected_at = None
    rate = rospy.Rate(10)
    while not rospy.is_shutdown():
        ie.publish(InteractiveMarkerUpdate(server_id="/set_initial_estimate", type=InteractiveMarkerUpdate.UPDATE, poses=[
            pose("hand_camera", "ee_link", 0.052, -0.013, 0.081, math.radians(12.5)),
            pose("lidar3d", "tripod_top", 0.15, 0.2, 0.12), pose("lidar2d", "base_link", 0.3, 0.0, 0.2)]))
        dl.publish(InteractiveMarkerUpdate(type=InteractiveMarkerUpdate.UPDATE, poses=[
            pose("lidar3d", "lidar3d", 0.94, 1.26, -0.10), pose("lidar2d", "lidar2d_link", 1.5, 0.2, 0.0)]))
        if it % 2 == 0:  # ~5 Hz, as collect_data
            r = CollectReadiness()
            r.header.stamp = rospy.Time.now()
            r.sensors = list(SENSORS)
            r.detected, r.still, r.fresh = [True, True, True, True], [True, True, True, False], [True, True, True, True]
            r.reasons = ["", "", "", "moving (board centroid moved 14 mm)"]
            r.ready, r.auto_save = False, auto["on"]
            r.message = "not ready: lidar2d: moving (board centroid moved 14 mm)"
            readiness.publish(r)
        if connected_at is None and progress.get_num_connections() > 0:
            connected_at = it
        if connected_at is not None and it - connected_at >= 20 and k < 25:
            k += 1
            m = OptimizationProgress()
            m.header.stamp = rospy.Time.now()
            m.iteration = k
            m.total_error = 5.0e4 * math.exp(-0.45 * k) + 310.0
            m.sensor_names = ["hand_camera", "world_camera", "lidar3d", "lidar2d"]
            m.sensor_rms = [12.0 * math.exp(-0.4 * k) + 0.45, 9.0 * math.exp(-0.35 * k) + 0.52,
                            0.08 * math.exp(-0.3 * k) + 0.011, 0.05 * math.exp(-0.3 * k) + 0.009]
            m.sensor_units = ["px", "px", "m", "m"]
            m.elapsed = 0.21 * k
            m.status = "starting" if k == 0 else ("converged" if k == 25 else "running")
            m.message = "ftol reached" if k == 25 else ""
            progress.publish(m)
        it += 1
        rate.sleep()


if __name__ == "__main__":
    main()
