"""Pinhole camera renderer of the calibration board (sub-pixel exact), and exact projection.

The board is a high-resolution texture with a known texture-pixel -> pattern-frame mapping
(``A``, 3x3). A frame is rendered at ``supersample`` x the resolution with the homography
``K_hi [r1 r2 t] A`` (cv2.warpPerspective), composited on a seeded cluttered background and
area-downscaled, so the board's corners land at their projections to a few hundredths of a
pixel. Pixel coordinates follow OpenCV: the top-left pixel's centre is (0, 0). Plumb-bob
distortion is supported (the ideal image is remapped). Pure Python; never imports rospy.
"""
import cv2
import numpy as np

from ..cvcompat import charuco_board_image
from ..geometry import invert


def board_texture(pattern, px_per_square=120):
    """Grey texture of the printed face and its mapping to the pattern frame.

    Returns
    -------
    texture : ndarray, shape (h, w), uint8
    A : ndarray, shape (3, 3)
        Maps texture pixel-centre coordinates ``(u, v, 1)`` to pattern-frame metres ``(x, y, 1)``.
    """
    sq = int(px_per_square)
    ppm = sq / pattern.size
    sx, sy = pattern.nx + 1, pattern.ny + 1
    if pattern.type == "charuco":
        squares = charuco_board_image(pattern, sq)
    else:
        iy, ix = np.mgrid[0:sy * sq, 0:sx * sq] // sq
        squares = np.where((ix + iy) % 2 == 0, 0, 255).astype(np.uint8)  # square (0, 0) black
    mx = max(int(round((pattern.border[0] - pattern.size) * ppm)), 0)
    my = max(int(round((pattern.border[1] - pattern.size) * ppm)), 0)
    texture = cv2.copyMakeBorder(squares, my, my, mx, mx, cv2.BORDER_CONSTANT, value=255)
    # texture edge coordinate e = u + 0.5; corner (0, 0) at edge (mx + sq, my + sq)
    A = np.array([[1.0 / ppm, 0.0, (0.5 - mx - sq) / ppm],
                  [0.0, 1.0 / ppm, (0.5 - my - sq) / ppm],
                  [0.0, 0.0, 1.0]])
    return texture, A


def cluttered_background(width, height, seed=0):
    """A seeded colour background (bgr8, shape (height, width, 3)) of blurred shapes and lines."""
    rng = np.random.default_rng([seed, 37])
    img = np.full((height, width, 3), rng.integers(60, 180, size=3), dtype=np.uint8)
    for _ in range(40):
        colour = tuple(int(c) for c in rng.integers(0, 256, size=3))
        kind = rng.integers(3)
        p = (int(rng.integers(0, width)), int(rng.integers(0, height)))
        if kind == 0:
            q = (int(rng.integers(0, width)), int(rng.integers(0, height)))
            cv2.rectangle(img, p, q, colour, -1)
        elif kind == 1:
            cv2.circle(img, p, int(rng.integers(5, 80)), colour, -1)
        else:
            q = (int(rng.integers(0, width)), int(rng.integers(0, height)))
            cv2.line(img, p, q, colour, int(rng.integers(1, 6)))
    return cv2.GaussianBlur(img, (0, 0), 2.0)


def project(K, D, T_cam_points, points):
    """Project points into the image.

    Parameters
    ----------
    K : ndarray, shape (3, 3)
    D : ndarray, shape (k,)
        Plumb-bob coefficients (zeros = ideal pinhole).
    T_cam_points : ndarray, shape (4, 4)
        Pose of the points' frame in the camera's optical frame.
    points : ndarray, shape (n, 3)

    Returns
    -------
    uv : ndarray, shape (n, 2), pixels
    depth : ndarray, shape (n,), metres along the optical axis
    """
    points = np.asarray(points, dtype=float)
    pc = points @ T_cam_points[:3, :3].T + T_cam_points[:3, 3]
    if D is None or not np.any(D):
        uv = pc[:, :2] / pc[:, 2:3]
        return uv @ K[:2, :2].T + K[:2, 2], pc[:, 2]
    uv, _ = cv2.projectPoints(pc.reshape(-1, 1, 3), np.zeros(3), np.zeros(3), K, np.asarray(D, dtype=float))
    return uv.reshape(-1, 2), pc[:, 2]


class CameraRenderer:
    """Renders one camera's view of the board.

    Parameters
    ----------
    K : ndarray, shape (3, 3)
    D : ndarray, shape (k,)
    width, height : int
    pattern : atom_rviz_calibration.geometry.patterns.Pattern
    seed : int
        Background seed.
    supersample : int
        Render at this factor, then area-downscale.
    """

    def __init__(self, K, D, width, height, pattern, seed=0, supersample=4):
        self.K, self.D = np.asarray(K, dtype=float), np.asarray(D if D is not None else np.zeros(5), dtype=float)
        self.width, self.height, self.pattern, self.s = int(width), int(height), pattern, int(supersample)
        self.texture, self.A = board_texture(pattern)
        self.back = np.full((8, 8), 90, np.uint8)  # the board's unprinted back face
        x0, x1, y0, y1 = pattern.extent
        self.A_back = np.array([[(x1 - x0) / 8, 0, x0 + (x1 - x0) / 16], [0, (y1 - y0) / 8, y0 + (y1 - y0) / 16],
                                [0, 0, 1.0]])
        self.tex2 = np.dstack([self.texture, np.full_like(self.texture, 255)])
        self.back2 = np.dstack([self.back, np.full_like(self.back, 255)])
        self.background = cluttered_background(self.width, self.height, seed)
        self.K_hi = self.k_hi(self.s)
        self._maps = None
        if np.any(self.D):
            u, v = np.meshgrid(np.arange(self.width, dtype=np.float32), np.arange(self.height, dtype=np.float32))
            pts = np.stack([u.ravel(), v.ravel()], axis=1).reshape(-1, 1, 2)
            ideal = cv2.undistortPoints(pts, self.K, self.D, P=self.K).reshape(self.height, self.width, 2)
            self._maps = (ideal[..., 0].astype(np.float32), ideal[..., 1].astype(np.float32))

    def k_hi(self, s):
        """Camera matrix of the ``s`` x supersampled image (pixel centres stay consistent)."""
        return np.array([[s * self.K[0, 0], s * self.K[0, 1], s * (self.K[0, 2] + 0.5) - 0.5],
                         [0.0, s * self.K[1, 1], s * (self.K[1, 2] + 0.5) - 0.5], [0.0, 0.0, 1.0]])

    def visible(self, T_cam_pattern):
        """True if the printed face of the board is at least partly in front of the camera."""
        return bool(np.any(project(self.K, self.D, T_cam_pattern, self.pattern.outline)[1] > 0.05))

    def render(self, T_cam_pattern, noise=2.0, rng=None, supersample=None):
        """A bgr8 frame, shape (height, width, 3), of the board at ``T_cam_pattern`` (4, 4).

        ``noise`` is the Gaussian sigma of the pixel intensity noise (grey levels, from ``rng``);
        ``supersample`` overrides the renderer's factor (the simulator uses 2 while moving).
        """
        T_p_c = invert(T_cam_pattern)
        front = T_p_c[2, 3] < 0  # camera on the -z side sees the printed face
        depth = project(self.K, self.D, T_cam_pattern, self.pattern.outline)[1]
        img = self.background.astype(np.float32)
        if np.all(depth > 0.02):
            self._draw_board(img, T_cam_pattern, front, int(supersample or self.s))
        if self._maps is not None:
            img = cv2.remap(img, self._maps[0], self._maps[1], cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
        if rng is not None and noise > 0:
            img += rng.normal(0.0, noise, size=img.shape[:2]).astype(np.float32)[..., None]
        return np.clip(img + 0.5, 0, 255).astype(np.uint8)

    def _draw_board(self, img, T_cam_pattern, front, s):
        """Composite the board into ``img`` (float32, in place), warping only its bounding box."""
        tex, A = (self.tex2, self.A) if front else (self.back2, self.A_back)
        H = (self.K_hi if s == self.s else self.k_hi(s)) @ T_cam_pattern[:3, [0, 1, 3]] @ A
        uv, _ = project(self.K, np.zeros(5), T_cam_pattern, self.pattern.outline)
        lo = np.floor(np.maximum(uv.min(axis=0) - 2, 0)).astype(int)
        hi = np.ceil(np.minimum(uv.max(axis=0) + 3, [self.width, self.height])).astype(int)
        if self._maps is not None:  # the distorted view is remapped from the whole ideal image
            lo, hi = np.zeros(2, int), np.array([self.width, self.height])
        if np.any(hi <= lo):
            return
        shift = np.array([[1.0, 0, -lo[0] * s], [0, 1.0, -lo[1] * s], [0, 0, 1.0]])
        size = (int(hi[0] - lo[0]) * s, int(hi[1] - lo[1]) * s)
        warped = cv2.warpPerspective(tex, shift @ H, size, flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT)
        small = cv2.resize(warped, (size[0] // s, size[1] // s), interpolation=cv2.INTER_AREA).astype(np.float32)
        board, alpha = small[..., 0], small[..., 1] / 255.0
        roi = img[lo[1]:hi[1], lo[0]:hi[0]]
        # the board channel is black outside the mask: premultiplied compositing
        roi *= (1.0 - alpha)[..., None]
        roi += board[..., None]

    def exact_corners(self, T_cam_pattern):
        """Projections (n_corners, 2) px of the pattern's corners and a mask of those in view (n,)."""
        uv, depth = project(self.K, self.D, T_cam_pattern, self.pattern.corners)
        inside = (depth > 0.05) & (uv[:, 0] >= 0) & (uv[:, 0] <= self.width - 1) & (uv[:, 1] >= 0) \
            & (uv[:, 1] <= self.height - 1)
        front = invert(T_cam_pattern)[2, 3] < 0
        return uv, inside & front
