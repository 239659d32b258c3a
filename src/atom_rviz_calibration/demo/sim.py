"""The demo world in one object: robots, board, scene, renderers; and the timeline of stops.

:class:`DemoSim` renders every sensor from the TRUE description; its ``transforms`` are the
NOMINAL ones (what a user's robot_state_publisher would put on TF). :class:`Timeline` moves the
arm and the board from stop to stop (smooth-step interpolation, slerp for the board) and holds
each stop for ``still_time`` seconds. Pure Python; never imports rospy.
"""
import numpy as np

from ..geometry import (invert, matrix_from_rotvec, rotvec_from_matrix, trans_quat_from_matrix,
                          transform)
from . import lidar, robot
from .camera import CameraRenderer
from .config import demo_pattern
from .depthcam import DepthRenderer

SENSORS = ("hand_camera", "world_camera", "lidar3d", "lidar2d", "rgbd_rgb", "rgbd_depth")


class DemoSim:
    """Sensors of the demo robot looking at the board.

    Parameters
    ----------
    seed : int
        Seed of the true description (atomic offsets) and of the scene's clutter.
    pattern_type : str
        ``"charuco"`` or ``"chessboard"``.
    supersample : int
        Camera render supersampling factor.
    nominal, true : geometry Robot, optional
        The descriptions (default: the demo's nominal one and its true one for ``seed``).
    biases : dict, optional
        {joint: position bias}: the true joint positions are the recorded ones plus these
        (radians, or metres for a prismatic joint); default the demo's :data:`.robot.JOINT_BIASES`.
    """

    def __init__(self, seed=0, pattern_type="charuco", supersample=4, nominal=None, true=None, biases=None):
        self.seed = int(seed)
        self.pattern = demo_pattern(pattern_type)
        self.nominal = nominal or robot.nominal_robot()
        self.true = true or robot.true_robot(self.seed)
        self.biases = dict(robot.JOINT_BIASES if biases is None else biases)
        self.scene = lidar.default_scene(self.seed)
        self.cameras = {s: CameraRenderer(*robot.camera_matrix(s), self.pattern, seed=self.seed + i,
                                          supersample=supersample)
                        for i, s in enumerate(robot.CAMERAS)}
        self.depth_cameras = {s: DepthRenderer(*robot.camera_matrix(s)[:1], *robot.camera_matrix(s)[2:])
                              for s in robot.DEPTH_CAMERAS}

    def true_joints(self, joints):
        """Where the joints really are when their encoders say ``joints`` ({name: position})."""
        return {name: q + self.biases.get(name, 0.0) for name, q in joints.items()}

    def sensor_pose(self, sensor, joints, true=True):
        """``T_world_<data frame>`` (4, 4) of ``sensor`` (true description at the true joint positions,
        or the nominal one at ``joints``)."""
        if true:
            return robot.sensor_pose(self.true, sensor, self.true_joints(joints))
        return robot.sensor_pose(self.nominal, sensor, joints)

    def T_cam_pattern(self, sensor, joints, T_world_pattern):
        """True pose (4, 4) of the pattern in camera ``sensor``'s optical frame."""
        return invert(self.sensor_pose(sensor, joints)) @ T_world_pattern

    def image(self, sensor, joints, T_world_pattern, noise=2.0, rng=None):
        """bgr8 frame (h, w, 3) of camera ``sensor``; ``noise`` in grey levels."""
        return self.cameras[sensor].render(self.T_cam_pattern(sensor, joints, T_world_pattern), noise, rng)

    def exact_corners(self, sensor, joints, T_world_pattern):
        """Exact corner projections (n, 2) px and in-view mask (n,) for camera ``sensor``."""
        return self.cameras[sensor].exact_corners(self.T_cam_pattern(sensor, joints, T_world_pattern))

    def cloud(self, joints, T_world_pattern, range_noise=0.01, rng=None, board_only=False):
        """3D LiDAR sweep (see :func:`lidar.scan3d`) in the ``lidar3d`` frame."""
        return lidar.scan3d(self.sensor_pose("lidar3d", joints), self.scene, T_world_pattern, self.pattern,
                            range_noise, rng, board_only=board_only)

    def scan(self, joints, T_world_pattern, range_noise=0.01, rng=None):
        """2D LiDAR scan (see :func:`lidar.scan2d`) in the ``lidar2d_link`` frame."""
        return lidar.scan2d(self.sensor_pose("lidar2d", joints), self.scene, T_world_pattern, self.pattern,
                            range_noise, rng)

    def depth(self, sensor, joints, T_world_pattern, board_only=False):
        """Noise-free depth (h, w) float metres (NaN = no return) of depth camera ``sensor`` and
        its board pixels (h, w) bool (see :meth:`.depthcam.DepthRenderer.clean`)."""
        return self.depth_cameras[sensor].clean(self.sensor_pose(sensor, joints), self.scene, T_world_pattern,
                                                self.pattern, board_only)

    def board_centre(self, sensor, joints, T_world_pattern):
        """The board's centre (3,) in ``sensor``'s data frame (true description), metres."""
        x0, x1, y0, y1 = self.pattern.extent
        T = invert(self.sensor_pose(sensor, joints)) @ T_world_pattern
        return T[:3, :3] @ np.array([(x0 + x1) / 2, (y0 + y1) / 2, 0.0]) + T[:3, 3]

    def transforms(self, joints):
        """Every joint's TF from the NOMINAL description: ``{"parent-child": {trans, quat, parent, child}}``."""
        out = {}
        for j in self.nominal.joints.values():
            t, q = trans_quat_from_matrix(j.transform(joints.get(j.name, 0.0)))
            out[f"{j.parent}-{j.child}"] = {"trans": [float(v) for v in t], "quat": [float(v) for v in q],
                                            "parent": j.parent, "child": j.child}
        return out


def _smooth(s):
    return s * s * (3.0 - 2.0 * s)


def interpolate_pose(T0, T1, s):
    """Pose between (4, 4) ``T0`` and ``T1`` at fraction ``s`` in [0, 1] (linear + slerp)."""
    R = T0[:3, :3] @ matrix_from_rotvec(s * rotvec_from_matrix(T0[:3, :3].T @ T1[:3, :3]))
    return transform(R, (1 - s) * T0[:3, 3] + s * T1[:3, 3])


class Timeline:
    """Where everything is at time ``t``: hold each stop ``still_time`` s, move ``move_time`` s.

    Parameters
    ----------
    stops : list of scenario.Stop
    still_time, move_time : float
        Seconds.
    loop : bool
        Start over after the last stop (else stay at the last stop).
    """

    def __init__(self, stops, still_time=3.0, move_time=2.0, loop=True):
        self.stops, self.still, self.move, self.loop = stops, float(still_time), float(move_time), loop
        self.period = self.still + self.move

    @property
    def duration(self):
        """Seconds of one pass through all stops."""
        return self.period * len(self.stops)

    def state(self, t):
        """``(joints dict, T_world_pattern (4, 4), stop index or None while moving)`` at ``t`` s."""
        n = len(self.stops)
        k = int(np.floor(t / self.period))
        if not self.loop and k >= n - 1:
            last = self.stops[-1]
            return dict(last.joints), last.T_world_pattern, n - 1
        k %= n
        tau = t - np.floor(t / self.period) * self.period
        a = self.stops[k]
        if tau < self.still:
            return dict(a.joints), a.T_world_pattern, k
        b = self.stops[(k + 1) % n]
        s = _smooth((tau - self.still) / self.move)
        joints = {name: (1 - s) * a.joints[name] + s * b.joints[name] for name in a.joints}
        return joints, interpolate_pose(a.T_world_pattern, b.T_world_pattern, s), None
