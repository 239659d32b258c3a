"""``calibrate -rv``: every sensor's current estimate in RViz while the solver runs.

Publishes on ``/tf`` each sensor's atomic transform as ``<parent_link> -> calibrated/<child_link>``
(never the real child frame, which set_initial_estimate owns) and on ``/calibrate/markers``
(MarkerArray, latched) the axes and name of every sensor's data frame at that estimate. A worker
thread publishes the newest estimate at :data:`RATE` Hz; the solver only hands it over
(:meth:`LiveView.update` copies a few matrices), so it is never blocked. All waits are wall-clock.
"""
import threading
import time

import numpy as np

from ..geometry import trans_quat_from_matrix

PREFIX = "calibrated/"
RATE = 10.0     # Hz
LINGER = 2.0    # s the final estimate keeps being published after the run
AXES = ((1.0, 0.1, 0.1), (0.1, 0.9, 0.1), (0.2, 0.4, 1.0))


def master_error():
    """None when rospy is importable and a master answers, else the one-line reason."""
    try:
        import rosgraph  # noqa: PLC0415
        import rospy  # noqa: F401, PLC0415
    except ImportError as exc:
        return f"-rv (--ros_visualization) needs ROS 1 (rospy): {exc}"
    if not rosgraph.is_master_online():
        return ("-rv (--ros_visualization) needs a running ROS master (start roscore, or set ROS_MASTER_URI), "
                f"none answers at {rosgraph.get_master_uri()}")
    return None


def sensor_frames(problem, A):
    """``[(sensor, parent, calibrated child frame, T_parent_child (4, 4), T_child_data (4, 4))]``."""
    out = []
    for s in problem.sensors:
        T = A.get(s.name)
        if T is None or not s.cal_child:
            continue
        T_cd = getattr(s, "T_child_data", None)
        out.append((s.name, s.cal_parent, PREFIX + s.cal_child, np.array(T, dtype=float),
                    np.eye(4) if T_cd is None else np.asarray(T_cd, dtype=float)))
    return out


class LiveView:
    """The publisher thread (rospy is imported here only)."""

    def __init__(self, problem):
        import rospy  # noqa: PLC0415
        from tf2_msgs.msg import TFMessage  # noqa: PLC0415
        from visualization_msgs.msg import MarkerArray  # noqa: PLC0415
        self.rospy = rospy
        if not rospy.core.is_initialized():
            rospy.init_node("calibrate", anonymous=True, disable_signals=True)
        self.problem = problem
        self.tf_pub = rospy.Publisher("/tf", TFMessage, queue_size=10)
        self.marker_pub = rospy.Publisher("/calibrate/markers", MarkerArray, queue_size=2, latch=True)
        self._lock = threading.Lock()
        self._A, self._fresh, self._until = None, False, None
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, daemon=True, name="live_view")
        self._thread.start()

    def update(self, A):
        """Hand over an estimate ``{sensor: T_parent_child (4, 4)}`` (copied; returns at once)."""
        copy = {k: np.array(v, dtype=float) for k, v in A.items()}
        with self._lock:
            self._A, self._fresh = copy, True

    def finish(self, A=None, linger=LINGER):
        """Publish the final estimate for ``linger`` s (wall clock), then stop the thread."""
        if A is not None:
            self.update(A)
        with self._lock:
            self._until = time.monotonic() + linger
        self._thread.join(linger + 2.0)
        self._stop.set()

    def _loop(self):
        period = 1.0 / RATE
        while not self._stop.is_set():
            tic = time.monotonic()
            with self._lock:
                A, fresh, until = self._A, self._fresh, self._until
                self._fresh = False
            if A is not None:
                try:
                    self._publish(A, markers=fresh)
                except Exception:  # noqa: BLE001 (a dying master must not stop the calibration)
                    pass
            if until is not None and tic >= until:
                return
            time.sleep(max(0.0, period - (time.monotonic() - tic)))

    def _publish(self, A, markers):
        from geometry_msgs.msg import Point, TransformStamped  # noqa: PLC0415
        from std_msgs.msg import ColorRGBA  # noqa: PLC0415
        from tf2_msgs.msg import TFMessage  # noqa: PLC0415
        from visualization_msgs.msg import Marker, MarkerArray  # noqa: PLC0415
        now = self.rospy.Time.now()
        msg, arr = TFMessage(), MarkerArray()
        for i, (name, parent, child, T, T_cd) in enumerate(sensor_frames(self.problem, A)):
            t, q = trans_quat_from_matrix(T)
            ts = TransformStamped()
            ts.header.stamp, ts.header.frame_id, ts.child_frame_id = now, parent, child
            tr, ro = ts.transform.translation, ts.transform.rotation
            tr.x, tr.y, tr.z = (float(v) for v in t)
            ro.x, ro.y, ro.z, ro.w = (float(v) for v in q)
            msg.transforms.append(ts)
            if not markers:
                continue
            axes = Marker(ns="axes", id=i, type=Marker.LINE_LIST, action=Marker.ADD)
            axes.header.frame_id, axes.header.stamp = child, now
            axes.pose.orientation.w, axes.scale.x = 1.0, 0.01
            o = T_cd[:3, 3]
            for k in range(3):
                axes.points += [Point(*map(float, o)), Point(*map(float, o + T_cd[:3, k] * 0.15))]
                axes.colors += [ColorRGBA(*AXES[k], 1.0)] * 2
            label = Marker(ns="names", id=i, type=Marker.TEXT_VIEW_FACING, action=Marker.ADD, text=f"{name} (calibrating)")
            label.header.frame_id, label.header.stamp = child, now
            label.pose.position.x, label.pose.position.y, label.pose.position.z = (float(v) for v in o + [0, 0, 0.06])
            label.pose.orientation.w, label.scale.z = 1.0, 0.05
            label.color = ColorRGBA(1.0, 1.0, 1.0, 1.0)
            arr.markers += [axes, label]
        if msg.transforms:
            self.tf_pub.publish(msg)
        if markers and arr.markers:
            self.marker_pub.publish(arr)
