"""The simulator's sensor stream as plain arrays, at any time ``t`` (seconds since the start).

Shared by the simulator node (live topics) and the bag writer, so both publish the same data.
Rendering uses the TRUE description; frames, depth images and sweeps seen while everything stands
still are rendered / ray-cast once per stop (full supersampling) and only get fresh noise; camera frames
while moving are rendered with 2x supersampling (they are never collected). Pure Python; never imports rospy.
"""
import os

import numpy as np

from . import held, robot
from .held import SCENARIOS
from .config import DemoError
from .depthcam import DepthRenderer
from .truth import ground_truth, pose_json
from .scenario import scenario as board_scenario
from .sim import DemoSim, Timeline

SENSOR_INDEX = {"hand_camera": 0, "world_camera": 1, "lidar3d": 2, "lidar2d": 3, "rgbd_rgb": 4, "rgbd_depth": 5}


class Stream:
    """Everything the demo's sensors and joints report over time.

    Parameters
    ----------
    seed : int
        Seeds the true description, the stops and every noise source.
    n_stops : int
    still_time, move_time : float
        Seconds standing still at each stop / moving between stops.
    loop : bool
        Start over after the last stop.
    pattern_type : str
        ``"charuco"`` or ``"chessboard"``.
    image_noise : float
        Image intensity noise sigma, grey levels.
    range_noise : float
        LiDAR range noise sigma, metres.
    supersample : int
        Camera render supersampling.
    depth_noise : float
        Depth camera noise sigma at 1 m, metres (grows with the square of the depth).
    scenario : str
        ``"board"`` (the board on its stand, the arm aims the hand camera at it) or ``"held"`` (the
        arm holds the board on its uncertain mount and shows it to the tripod's sensors, see
        :mod:`.held`).
    """

    def __init__(self, seed=0, n_stops=20, still_time=3.0, move_time=2.0, loop=True, pattern_type="charuco",
                 image_noise=2.0, range_noise=0.01, supersample=4, depth_noise=robot.DEPTH_NOISE_AT_1M,
                 scenario="board"):
        if scenario not in SCENARIOS:
            raise DemoError(f"scenario: expected one of {', '.join(SCENARIOS)}, got {scenario!r}")
        self.seed, self.image_noise, self.range_noise = int(seed), float(image_noise), float(range_noise)
        self.depth_noise, self.scenario = float(depth_noise), scenario
        if scenario == "held":
            self.sim = held.held_sim(seed, pattern_type, supersample=supersample)
            self.stops = held.held_stops(self.sim, n_stops, seed)
        else:
            self.sim = DemoSim(seed, pattern_type, supersample)
            self.stops = board_scenario(n_stops, seed, self.sim.pattern)
        self.timeline = Timeline(self.stops, still_time, move_time, loop)
        self.rngs = {s: np.random.default_rng([self.seed, k, 71]) for s, k in SENSOR_INDEX.items()}
        self._cache = {}

    def state(self, t):
        """``(joints {name: rad}, T_world_pattern (4, 4), stop index or None)`` at ``t`` s (a held
        board moves with the arm: its pose is the true robot's at the joints' true positions)."""
        joints, T_wp, stop = self.timeline.state(t)
        if self.scenario == "held" and stop is None:
            T_wp = self.sim.true.fk("world", "pattern_link", self.sim.true_joints(joints))
        return joints, T_wp, stop

    def image(self, sensor, t):
        """bgr8 frame (480, 640, 3) of camera ``sensor`` at ``t``."""
        joints, T_wp, stop = self.state(t)
        cam = self.sim.cameras[sensor]
        cached = self._cache.get(sensor)  # one entry per sensor: safe with one thread per sensor
        if stop is not None and cached is not None and cached[0] == stop:
            clean = cached[1]
        else:
            # moving frames (never collected: collections are taken at stops) render 2x, still ones 4x
            ss = None if stop is not None else min(2, cam.s)
            clean = cam.render(self.sim.T_cam_pattern(sensor, joints, T_wp), noise=0.0,
                               supersample=ss).astype(np.float32)
            if stop is not None:
                self._cache[sensor] = (stop, clean)
        rng = self.rngs[sensor]
        if self.image_noise > 0:
            noisy = clean + rng.normal(0.0, self.image_noise, size=clean.shape[:2]).astype(np.float32)[..., None]
        else:
            noisy = clean
        return np.clip(noisy + 0.5, 0, 255).astype(np.uint8)

    def _clean(self, sensor, t, cast):
        """The noise-free data of ``sensor`` at ``t``, ray-cast once per stop while still."""
        joints, T_wp, stop = self.state(t)
        cached = self._cache.get(sensor)
        if stop is not None and cached is not None and cached[0] == stop:
            return cached[1]
        clean = cast(joints, T_wp, 0.0)
        if stop is not None:
            self._cache[sensor] = (stop, clean)
        return clean

    def cloud(self, t):
        """3D LiDAR sweep at ``t``: dict of ``points`` (n, 3) float32, ``intensity``, ``ring``, ``on_board``.

        Gaussian range noise (``range_noise`` m) moves each point along its ray.
        """
        clean = self._clean("lidar3d", t, self.sim.cloud)
        out = dict(clean)
        if self.range_noise > 0 and len(clean["points"]):
            p = clean["points"].astype(np.float64)
            r = np.linalg.norm(p, axis=1)
            noise = self.rngs["lidar3d"].normal(0.0, self.range_noise, size=len(r))
            out["points"] = (p * ((r + noise) / r)[:, None]).astype(np.float32)
        return out

    def scan(self, t):
        """2D LiDAR scan at ``t``: dict of ``ranges`` (n,) float32 (inf = no return), ``on_board``."""
        clean = self._clean("lidar2d", t, self.sim.scan)
        out = dict(clean)
        if self.range_noise > 0:
            noise = self.rngs["lidar2d"].normal(0.0, self.range_noise, size=len(clean["ranges"]))
            out["ranges"] = (clean["ranges"] + noise).astype(np.float32)  # inf stays inf
        return out

    def depth(self, sensor, t):
        """Depth image (h, w) uint16 millimetres (0 = no return) of depth camera ``sensor`` at ``t``."""
        z, _ = self._clean(sensor, t, lambda joints, T_wp, _noise: self.sim.depth(sensor, joints, T_wp))
        return DepthRenderer.noisy_mm(z, self.depth_noise, self.rngs[sensor])

    def joint_state(self, t):
        """``(names, positions)`` of the arm joints at ``t``."""
        joints, _, _ = self.state(t)
        names = list(robot.ARM_JOINTS)
        return names, [float(joints[n]) for n in names]

    def true_urdf(self):
        """URDF text of the true description (with the held board's mount in that scenario)."""
        return held.held_urdfs(self.seed)[1] if self.scenario == "held" else robot.true_urdf(self.seed)

    def ground_truth(self, true_urdf_path):
        """Ground-truth dict (true atomic transforms, per-stop true pattern poses and timing; the
        mount under ``additional_tfs`` in the held-board scenario)."""
        gt = ground_truth(self.sim, self.stops, self.seed, "simulator", None, self.range_noise, self.image_noise,
                          held.ADDITIONAL if self.scenario == "held" else None, self.depth_noise)
        gt["true_urdf"] = os.path.abspath(true_urdf_path)
        gt["still_time"], gt["move_time"] = self.timeline.still, self.timeline.move
        gt["stops"] = [{"index": i, "kind": st.kind, "t_start": i * self.timeline.period,
                        "t_end": i * self.timeline.period + self.timeline.still,
                        "joints": {k: float(v) for k, v in st.joints.items()},
                        "T_world_pattern": pose_json(st.T_world_pattern)} for i, st in enumerate(self.stops)]
        return gt
