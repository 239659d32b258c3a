"""Depth camera rendering of the demo scene (the board, the floor, the room and clutter boxes).

One ray per pixel centre through the camera matrix, cast with :func:`.lidar.cast_rays`; the
depth is the hit's ``z`` in the optical frame. Gaussian depth noise of ``noise_at_1m * z^2``
(as structured-light and time-of-flight cameras); no return outside ``RANGE`` (0.3-6 m). Images
are 16UC1 millimetres (0 = no return), as a ROS depth driver publishes them. Pure Python; never
imports rospy.
"""
import numpy as np

from .lidar import BOARD, cast_rays

RANGE = (0.3, 6.0)  # m: nearest and farthest depth with a return


class DepthRenderer:
    """Renders one depth camera.

    Parameters
    ----------
    K : ndarray, shape (3, 3)
    width, height : int
    """

    def __init__(self, K, width, height):
        self.K, self.width, self.height = np.asarray(K, dtype=float), int(width), int(height)
        v, u = np.indices((self.height, self.width))
        ray = np.column_stack([(u.ravel() - K[0, 2]) / K[0, 0], (v.ravel() - K[1, 2]) / K[1, 1],
                               np.ones(u.size)])
        self.norm = np.linalg.norm(ray, axis=1)  # range = z * norm
        self.dirs = ray / self.norm[:, None]

    def clean(self, T_world_cam, scene, T_world_pattern, pattern, board_only=False):
        """Noise-free depth (h, w) float metres (NaN = no return) and the board's pixels (h, w) bool.

        ``T_world_cam`` (4, 4) is the optical frame's true pose; ``board_only`` casts against the
        board alone (the ``--labels perfect`` fast path).
        """
        t, hit = cast_rays(T_world_cam[:3, 3], self.dirs @ T_world_cam[:3, :3].T, None if board_only else scene,
                           T_world_pattern, pattern)
        z = t / self.norm
        ok = np.isfinite(z) & (z >= RANGE[0]) & (z <= RANGE[1])
        z = np.where(ok, z, np.nan)
        return z.reshape(self.height, self.width), (ok & (hit == BOARD)).reshape(self.height, self.width)

    @staticmethod
    def noisy_mm(z, noise_at_1m, rng):
        """uint16 millimetres (0 = no return) of depth ``z`` (h, w) metres plus its noise (sigma
        ``noise_at_1m * z^2``, from ``rng``; none when ``rng`` is None)."""
        if rng is not None and noise_at_1m > 0:
            z = z + rng.normal(0.0, 1.0, z.shape) * noise_at_1m * np.nan_to_num(z) ** 2
        return np.round(np.nan_to_num(z, nan=0.0) * 1000.0).clip(0, 65535).astype(np.uint16)
