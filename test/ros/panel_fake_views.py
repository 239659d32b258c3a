"""The stand-in collect_data's newer views for the panel screenshot tests: get_summary and
/collect_data/revision, show_collection (a drawn image per camera, a labelled cloud per LiDAR, the
pattern's outline), /collect_data/coverage with a coverage image per camera, and the static TF those
frames need. Drawn, not computed: not a test of the real node."""
import json
import math

import cv2
import numpy as np
import rospy
import tf2_ros
from geometry_msgs.msg import Point, TransformStamped
from sensor_msgs import point_cloud2
from sensor_msgs.msg import Image, PointField
from std_msgs.msg import ColorRGBA, Header, Int64
from visualization_msgs.msg import Marker, MarkerArray

from atom_rviz_calibration.msg import Coverage
from atom_rviz_calibration.srv import GetSummary, GetSummaryResponse, ShowCollection, ShowCollectionResponse

CAMERAS = ["hand_camera", "world_camera"]
LIDARS = {"lidar3d": "lidar3d", "lidar2d": "lidar2d_link"}
FRAMES = {"tripod_top": (0.0, -0.6, 1.2), "lidar3d": (0.0, 0.2, 0.1), "lidar2d_link": (0.3, 0.0, 0.2),
          "base_link": (0.0, 0.0, 0.0)}


def image_msg(bgr, frame):
    m = Image()
    m.header = Header(stamp=rospy.Time.now(), frame_id=frame)
    m.height, m.width = bgr.shape[:2]
    m.encoding, m.step = "bgr8", bgr.shape[1] * 3
    m.data = bgr.tobytes()
    return m


def board_corners(c, cam):
    """10 x 7 inner corners, placed differently per collection and camera (px)."""
    ox, oy = 120 + 25 * (c % 5) + (40 if cam == "world_camera" else 0), 90 + 18 * (c % 4)
    angle = math.radians(-8 + 4 * (c % 5))
    pts = []
    for j in range(7):
        for i in range(10):
            x, y = 32 * i, 32 * j
            pts.append((ox + x * math.cos(angle) - y * math.sin(angle), oy + x * math.sin(angle) + y * math.cos(angle)))
    return pts


def collection_image(c, cam, partial):
    img = np.full((480, 640, 3), 70, np.uint8)
    pts = board_corners(c, cam)
    hull = cv2.convexHull(np.array(pts, np.float32)).astype(np.int32)
    cv2.fillConvexPoly(img, hull, (205, 205, 205))
    shown = pts[:52] if partial else pts
    for k, (x, y) in enumerate(shown):
        cv2.circle(img, (int(x), int(y)), 3, (0, 200, 0), -1)
        if k % 10 == 0:
            cv2.putText(img, str(k), (int(x) + 4, int(y) - 4), cv2.FONT_HERSHEY_SIMPLEX, 0.35, (0, 90, 0), 1)
    x0, y0 = pts[0]
    cv2.circle(img, (int(x0), int(y0)), 9, (255, 60, 0), 2)
    cv2.arrowedLine(img, (int(x0), int(y0)), (int(pts[3][0]), int(pts[3][1])), (0, 0, 255), 2)
    cv2.arrowedLine(img, (int(x0), int(y0)), (int(pts[30][0]), int(pts[30][1])), (0, 255, 0), 2)
    cv2.putText(img, "collection %03d  %s: %d corners%s" % (c, cam, len(shown), " (partial)" if partial else ""),
                (10, 22), cv2.FONT_HERSHEY_SIMPLEX, 0.55, (255, 255, 255), 1)
    return img


def coverage_image(cam, collections):
    img = np.full((480, 640, 3), 40, np.uint8)
    heat = np.zeros((6, 8))
    for c in range(collections):
        for x, y in board_corners(c, cam):
            heat[min(5, int(y // 80)), min(7, int(x // 80))] += 1
    top = max(1.0, heat.max())
    for r in range(6):
        for q in range(8):
            v = heat[r, q] / top
            colour = (int(40 + 30 * (1 - v)), int(60 + 180 * v), int(200 * (1 - v)))
            cv2.rectangle(img, (q * 80 + 1, r * 80 + 1), (q * 80 + 79, r * 80 + 79), colour, -1)
    cv2.putText(img, "%s: corners of %d collections" % (cam, collections), (10, 22), cv2.FONT_HERSHEY_SIMPLEX,
                0.55, (255, 255, 255), 1)
    return img


def lidar_cloud(c, lidar, frame):
    rng = np.random.RandomState(c)
    fields = [PointField("x", 0, PointField.FLOAT32, 1), PointField("y", 4, PointField.FLOAT32, 1),
              PointField("z", 8, PointField.FLOAT32, 1), PointField("label", 12, PointField.FLOAT32, 1)]
    pts = []
    if lidar == "lidar3d":
        for k in range(1500):  # the room: other points
            a = rng.uniform(-math.pi, math.pi)
            pts.append((3.0 * math.cos(a), 3.0 * math.sin(a), rng.uniform(-0.5, 1.0), 0.0))
        for i in range(30):  # the board: 0.8 x 0.6 m, 1.5 m ahead
            for j in range(22):
                label = 2.0 if i in (0, 29) else 1.0
                pts.append((1.5, -0.4 + i * 0.8 / 29 + 0.05 * (c % 3), -0.3 + j * 0.6 / 21, label))
    else:
        for k in range(360):
            a = math.radians(k)
            r = 1.4 if -20 < k < 20 else 3.5
            label = 0.0 if not -20 < k < 20 else (2.0 if abs(k) == 19 else 1.0)
            pts.append((r * math.cos(a), r * math.sin(a), 0.0, label))
    return point_cloud2.create_cloud(Header(stamp=rospy.Time.now(), frame_id=frame), fields, pts)


def pattern_markers(c):
    outline = Marker(type=Marker.LINE_STRIP, ns="pattern", id=0, action=Marker.ADD)
    outline.header.frame_id = "world"
    outline.scale.x = 0.01
    outline.color = ColorRGBA(1.0, 0.6, 0.0, 1.0)
    outline.pose.orientation.w = 1.0
    y0 = 0.05 * (c % 3)
    for x, y, z in ((1.2, -0.4 + y0, 0.6), (1.2, 0.4 + y0, 0.6), (1.2, 0.4 + y0, 1.2), (1.2, -0.4 + y0, 1.2),
                    (1.2, -0.4 + y0, 0.6)):
        outline.points.append(Point(x, y, z))
    label = Marker(type=Marker.TEXT_VIEW_FACING, ns="pattern", id=1, action=Marker.ADD, text="pattern (collection %03d)" % c)
    label.header.frame_id = "world"
    label.pose.position = Point(1.2, y0, 1.3)
    label.pose.orientation.w = 1.0
    label.scale.z = 0.08
    label.color = ColorRGBA(1.0, 1.0, 1.0, 1.0)
    return MarkerArray(markers=[outline, label])


def coverage_msg(collections):
    m = Coverage()
    m.header.stamp = rospy.Time.now()
    m.n_collections = collections
    m.sensors = ["hand_camera", "lidar3d", "lidar2d"]
    m.target_sigma = [0.002, 0.002, 0.002, math.radians(0.1), math.radians(0.1), math.radians(0.1)]
    m.percent = [100, 100, 84, 100, 100, 92, 100, 71, 56, 88, 100, 100, 100, 100, 0, 23, 100, 64]
    m.sigma = [t * 100.0 / max(p, 1e-9) if p else float("nan")
               for t, p in zip(m.target_sigma * 3, m.percent)]
    m.weakest = "lidar2d z"
    m.hint = "lidar2d z: raise and lower the board (or tilt it towards the scan plane) in the next collections"
    m.sufficient = False
    m.message = "coverage 83 % — weakest: lidar2d z (unobservable so far), then lidar2d roll (σ 0.43°, target 0.10°)"
    return m


class FakeViews(object):
    """Serves and publishes the views for @p rows (the summary rows of the fake dataset)."""

    def __init__(self, rows, partial):
        self.rows, self.partial = rows, partial
        self.revision = rospy.Publisher("/collect_data/revision", Int64, queue_size=1, latch=True)
        self.revision.publish(Int64(1))
        self.services = [rospy.Service("/collect_data/get_summary", GetSummary, self.summary),
                         rospy.Service("/collect_data/show_collection", ShowCollection, self.show)]
        self.images = {c: rospy.Publisher("/collect_data/selected/%s/image" % c, Image, queue_size=1, latch=True)
                       for c in CAMERAS}
        self.clouds = {l: rospy.Publisher("/collect_data/selected/%s/points" % l, point_cloud2.PointCloud2,
                                          queue_size=1, latch=True) for l in LIDARS}
        self.markers = rospy.Publisher("/collect_data/selected/markers", MarkerArray, queue_size=1, latch=True)
        cov = rospy.Publisher("/collect_data/coverage", Coverage, queue_size=1, latch=True)
        cov.publish(coverage_msg(len(rows)))
        self.coverage_images = []
        for cam in CAMERAS:
            p = rospy.Publisher("/collect_data/coverage/%s/image" % cam, Image, queue_size=1, latch=True)
            p.publish(image_msg(coverage_image(cam, len(rows)), cam + "_optical_frame"))
            self.coverage_images.append(p)
        self.coverage = cov
        self.tf = tf2_ros.StaticTransformBroadcaster()
        transforms = []
        for child, (x, y, z) in FRAMES.items():
            t = TransformStamped()
            t.header.stamp, t.header.frame_id, t.child_frame_id = rospy.Time.now(), "world", child
            t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = x, y, z
            t.transform.rotation.w = 1.0
            transforms.append(t)
        self.tf.sendTransform(transforms)

    def summary(self, req):
        return GetSummaryResponse(True, "", 1, len(self.rows), True, json.dumps(self.rows), [])

    def show(self, req):
        name = req.collection_name
        keys = [r["key"] for r in self.rows]
        if name and name not in keys:
            return ShowCollectionResponse(False, "no collection %r (collections: %s)" % (name, ", ".join(keys)))
        if not name:
            return ShowCollectionResponse(True, "view cleared")
        c = int(name)
        for cam, pub in self.images.items():
            pub.publish(image_msg(collection_image(c, cam, self.partial(c, cam)), cam + "_optical_frame"))
        for lidar, pub in self.clouds.items():
            pub.publish(lidar_cloud(c, lidar, LIDARS[lidar]))
        self.markers.publish(pattern_markers(c))
        return ShowCollectionResponse(True, "collection %s on /collect_data/selected/: 2 images, 2 clouds, the "
                                            "pattern's pose (PnP of hand_camera)" % name)
