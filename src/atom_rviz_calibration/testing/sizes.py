"""Sensor data at the sizes users have, rendered with known truth (for benchmarks, the soak and tests).

- cameras: 1920x1080 and 3840x2160 bgr8 views of the demo board (ChArUco 11x8 of 6 cm, or the
  chessboard of the same size), rendered by :class:`~atom_rviz_calibration.demo.camera.CameraRenderer`
  (exact corners known), 2 grey levels of noise;
- a 128-ring LiDAR (128 x 2048 points, 45 degrees vertical field of view, organised, NaN where a
  ray has no return) in the demo room with the board 2.2 m ahead, 1 cm range noise;
- a 1280x720 depth image of the board (uint16 millimetres, 0 = no return).

Pure numpy / OpenCV; never imports rospy.
"""
import numpy as np

from ..demo.camera import CameraRenderer
from ..demo.config import demo_pattern
from ..demo.lidar import BOARD, cast_rays, default_scene
from ..geometry import matrix_from_rotvec, transform
from . import depth as depth_cam

#: image sizes (width, height) benchmarked
CAMERA_SIZES = {"1080p": (1920, 1080), "4k": (3840, 2160)}
LIDAR_RINGS, LIDAR_COLUMNS, LIDAR_FOV_DEG = 128, 2048, 45.0
DEPTH_SIZE = (1280, 720)
#: field layout of the 128-ring cloud (32 bytes a point, as Ouster-like drivers publish)
CLOUD_DTYPE = np.dtype({"names": ["x", "y", "z", "intensity", "t", "ring", "reflectivity", "range"],
                        "formats": ["<f4", "<f4", "<f4", "<f4", "<u4", "<u2", "<u2", "<u4"],
                        "offsets": [0, 4, 8, 12, 16, 20, 22, 24], "itemsize": 32})


def camera_matrix(width, height):
    """Pinhole K (3, 3) of a camera with a 60-degree horizontal field of view, no distortion."""
    f = 0.5 * width / np.tan(np.deg2rad(30.0))
    return np.array([[f, 0.0, (width - 1) / 2.0], [0.0, f, (height - 1) / 2.0], [0.0, 0.0, 1.0]])


def board_pose(pattern, distance, rotvec=(0.0, 0.0, 0.0), offset=(0.0, 0.0)):
    """``T_cam_pattern`` (4, 4): the board's centre ``distance`` m ahead (shifted ``offset`` m in the
    image plane), its printed face towards the camera, turned by ``rotvec`` (rad) about its centre."""
    x0, x1, y0, y1 = pattern.extent
    centre = np.array([(x0 + x1) / 2.0, (y0 + y1) / 2.0, 0.0])
    R = matrix_from_rotvec(np.asarray(rotvec, dtype=float))
    return transform(R, np.array([offset[0], offset[1], distance]) - R @ centre)


class CameraSource:
    """Frames of one camera at a real size.

    Parameters
    ----------
    width, height : int
    pattern_type : str
        ``"charuco"`` or ``"chessboard"`` (the demo board's layout either way).
    board : bool
        False: the board is out of view (the labeller's slowest case for chessboards).
    supersample : int
        Renderer supersampling (2 keeps 4K renders to about a second).
    """

    def __init__(self, width, height, pattern_type="charuco", board=True, supersample=2, seed=0):
        self.pattern = demo_pattern(pattern_type)
        self.K, self.D = camera_matrix(width, height), np.zeros(5)
        self.renderer = CameraRenderer(self.K, self.D, width, height, self.pattern, seed=seed, supersample=supersample)
        self.board = board
        self._views = {}

    def pose(self, k):
        """Board pose of view ``k``: the board fills about half the image width, tilted up to 25 deg."""
        f = self.K[0, 0]
        x0, x1, _, _ = self.pattern.extent
        distance = (x1 - x0) * f / (0.5 * self.renderer.width)
        tilts = [(0.0, 0.0, 0.0), (0.3, -0.2, 0.1), (-0.25, 0.35, -0.2), (0.15, 0.4, 0.3)]
        if not self.board:
            return board_pose(self.pattern, -distance)  # behind the camera
        return board_pose(self.pattern, distance, tilts[k % len(tilts)], (0.05 * (k % 3 - 1), 0.03 * (k % 2)))

    def frame(self, k=0, noise=2.0, rng=None):
        """``(image (h, w, 3) uint8 bgr, exact corners (n, 2) px, in view (n,) bool)`` of view ``k``
        (each view is rendered once; every frame gets its own Gaussian noise, ``noise`` grey levels)."""
        if k not in self._views:
            T = self.pose(k)
            uv, inside = self.renderer.exact_corners(T)
            self._views[k] = (self.renderer.render(T, 0.0), uv, inside & self.board)
        img, uv, inside = self._views[k]
        if noise > 0:
            rng = rng or np.random.default_rng(k)
            n = rng.normal(0.0, noise, img.shape[:2]).astype(np.float32)[..., None]
            img = np.clip(img.astype(np.float32) + n + 0.5, 0, 255).astype(np.uint8)
        return img, uv, inside


def lidar_directions(rings=LIDAR_RINGS, columns=LIDAR_COLUMNS, fov_deg=LIDAR_FOV_DEG):
    """Unit ray directions (rings * columns, 3) in the LiDAR frame, ring-major (an organised cloud
    ``rings`` rows high), and the ring id of each ray (n,)."""
    el = np.deg2rad(np.linspace(-fov_deg / 2.0, fov_deg / 2.0, rings))
    az = np.linspace(np.pi, -np.pi, columns, endpoint=False)  # a scan sweeps from behind, clockwise
    E, A = np.meshgrid(el, az, indexing="ij")
    dirs = np.stack([np.cos(E) * np.cos(A), np.cos(E) * np.sin(A), np.sin(E)], axis=-1).reshape(-1, 3)
    return dirs, np.repeat(np.arange(rings, dtype=np.uint16), columns)


class LidarSource:
    """Sweeps of a 128-ring LiDAR 1 m above the floor of the demo room, the board ``distance`` m ahead."""

    def __init__(self, distance=2.2, seed=0):
        self.pattern = demo_pattern("charuco")
        self.scene = default_scene(seed)
        self.T_world_lidar = transform(t=[0.0, 0.0, 1.0])
        self.dirs, self.rings = lidar_directions()
        x0, x1, y0, y1 = self.pattern.extent
        centre = np.array([(x0 + x1) / 2.0, (y0 + y1) / 2.0, 0.0])
        # pattern x -> world -y, pattern y -> world -z, pattern z -> world +x (face towards the LiDAR)
        R = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
        self.T_world_pattern = transform(R, np.array([distance, 0.0, 1.1]) - R @ centre)
        self.centre = np.array([distance, 0.0, 0.1])  # the board's centre in the LiDAR frame

    def sweep(self, rng=None, range_noise=0.01):
        """``(cloud (n,) CLOUD_DTYPE, on_board (n,) bool)``; n = 128 * 2048, NaN rows for no return."""
        t, hit = cast_rays(self.T_world_lidar[:3, 3], self.dirs, self.scene, self.T_world_pattern, self.pattern)
        if rng is not None and range_noise > 0:
            t = t + rng.normal(0.0, range_noise, size=t.shape)
        ok = np.isfinite(t) & (t > 0.3)
        cloud = np.zeros(len(t), dtype=CLOUD_DTYPE)
        xyz = np.where(ok[:, None], self.dirs * np.where(ok, t, 0.0)[:, None], np.nan)
        cloud["x"], cloud["y"], cloud["z"] = xyz[:, 0], xyz[:, 1], xyz[:, 2]
        cloud["intensity"] = np.where(hit == BOARD, 100.0, 40.0)
        cloud["t"] = np.tile(np.arange(LIDAR_COLUMNS, dtype=np.uint32) * 48828, LIDAR_RINGS)  # ns, 10 Hz
        cloud["ring"] = self.rings
        cloud["range"] = np.where(ok, np.round(np.where(ok, t, 0.0) * 1000.0), 0).astype(np.uint32)
        return cloud, ok & (hit == BOARD)


class DepthSource:
    """1280x720 depth frames (uint16 mm) of the board 1.5 m ahead, slightly turned."""

    def __init__(self, width=DEPTH_SIZE[0], height=DEPTH_SIZE[1]):
        self.pattern = demo_pattern("charuco")
        f = 0.5 * width / np.tan(np.deg2rad(35.0))
        self.info = depth_cam.depth_info(width, height, f)
        self.T = board_pose(self.pattern, 1.5, (0.2, 0.3, 0.0))

    def frame(self, rng=None):
        """``(depth (h, w) uint16 mm, board mask (h, w) bool)``."""
        z, mask = depth_cam.render(self.T, self.pattern, self.info, 0.002, rng or np.random.default_rng(0))
        return np.round(z * 1000.0).astype(np.uint16), mask
