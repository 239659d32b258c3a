"""The estimate (:class:`State`), where each parameter sits in the global vector (:class:`Layout`)
and how a solver step changes the estimate (:func:`apply_step`).

Parametrisation (local increments, re-based after every accepted step): a rigid transform being
calibrated (a sensor's atomic transform, an additional transform, a fixed pattern's pose, a
per-view pattern pose) moves as ``X = X0 @ [R(w) | t]``, with ``w`` a rotation vector (rad) and
``t`` metres, both zero at the current estimate; parameter order ``[wx wy wz tx ty tz]``. Camera
intrinsics (``[fx fy cx cy d...]``) and joint parameters (``origin_x`` ... ``origin_yaw`` in m /
rad, ``position_bias`` in rad or m) are absolute values. Pure numpy.
"""
from dataclasses import dataclass, field

import numpy as np

from .joints import PARAMS

SIX = ("rx", "ry", "rz", "tx", "ty", "tz")


@dataclass
class State:
    """The estimate.

    Attributes
    ----------
    A : dict
        {sensor: atomic transform (4, 4)}.
    B : ndarray, shape (V, 4, 4)
        Pattern pose (pattern parent link -> pattern) of every view (one collection x one
        pattern); the views of a fixed pattern all hold the same pose.
    K : dict
        {camera: intrinsics vector}.
    T : dict
        {additional transform name: (4, 4)}.
    J : dict
        {joint: (7,) ``origin_x, origin_y, origin_z, origin_roll, origin_pitch, origin_yaw,
        position_bias``}.
    """
    A: dict
    B: np.ndarray
    K: dict
    T: dict = field(default_factory=dict)
    J: dict = field(default_factory=dict)

    def copy(self):
        return State({k: v.copy() for k, v in self.A.items()}, self.B.copy(), {k: v.copy() for k, v in self.K.items()},
                     {k: v.copy() for k, v in self.T.items()}, {k: v.copy() for k, v in self.J.items()})


class Layout:
    """Indices of the global parameters: atomic transforms, intrinsics, additional transforms,
    joint parameters, fixed patterns' poses (6 each, except intrinsics and joints).

    Per-view pattern poses (patterns that are neither fixed nor anchored) are *local* blocks of
    6, one per view (``n_local`` = number of views, 0 when no pattern has per-view poses; a view
    of another pattern then has an all-zero local block). ``names`` lists ``(block, axis)`` of
    every global parameter, e.g. ``("lidar2d", "tz")`` or ``("joint elbow_joint", "position_bias")``.
    """

    def __init__(self, problem):
        self.atomic, self.intr, self.tfs, self.joints, self.patterns = {}, {}, {}, {}, {}
        self.names, n = [], 0

        def add(table, key, label, axes):
            nonlocal n
            table[key] = np.arange(n, n + len(axes))
            self.names.extend((label, a) for a in axes)
            n += len(axes)
        for s in problem.sensors:
            if not s.anchored:
                add(self.atomic, s.name, s.name, SIX)
        if problem.options.optimize_intrinsics:
            for s in problem.sensors:
                if s.is_camera:
                    k = len(s.intrinsics)
                    add(self.intr, s.name, s.name + " intrinsics", ["fx", "fy", "cx", "cy"] + [f"d{i}" for i in range(k - 4)])
        for name in problem.tfs:
            add(self.tfs, name, f"additional_tf {name}", SIX)
        for name, jm in problem.joints.items():
            add(self.joints, name, f"joint {name}", [PARAMS[i] for i in jm.calibrated])
        for p in problem.patterns:
            if p.fixed and not p.anchored:
                add(self.patterns, p.name, p.name, SIX)
        self.n_global = n
        self.local_views = np.array([problem.patterns[k].per_view for k in problem.view_pattern], bool)
        self.n_local = len(problem.views) if self.local_views.any() else 0

    @property
    def pattern(self):
        """The global indices of the (first) fixed pattern's pose, or None."""
        return next(iter(self.patterns.values()), None)


def exp_increment(delta):
    """(4, 4) ``[R(w) | t]`` from a 6-vector ``[w, t]``."""
    from ..geometry import matrix_from_rotvec
    T = np.eye(4)
    T[:3, :3] = matrix_from_rotvec(delta[:3])
    T[:3, 3] = delta[3:6]
    return T


def exp_batch(d):
    """(n, 4, 4) from (n, 6) increments (Rodrigues, vectorised)."""
    w, t = d[:, :3], d[:, 3:]
    th = np.linalg.norm(w, axis=1)
    small = th < 1e-12
    k = w / np.where(small, 1.0, th)[:, None]
    K = np.zeros((len(d), 3, 3))
    K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -k[:, 2], k[:, 1], -k[:, 0]
    K = K - np.swapaxes(K, 1, 2)
    s, c = np.sin(th)[:, None, None], (1 - np.cos(th))[:, None, None]
    T = np.tile(np.eye(4), (len(d), 1, 1))
    T[:, :3, :3] += s * K + c * (K @ K)
    T[:, :3, 3] = t
    return T


def apply_step(problem, state, dg, dl):
    """New State after global step ``dg`` (n_global,) and local steps ``dl`` (V, 6) or None."""
    lay = problem.layout
    out = state.copy()
    for name, idx in lay.atomic.items():
        out.A[name] = state.A[name] @ exp_increment(dg[idx])
    for name, idx in lay.intr.items():
        out.K[name] = state.K[name] + dg[idx]
    for name, idx in lay.tfs.items():
        out.T[name] = state.T[name] @ exp_increment(dg[idx])
    for name, idx in lay.joints.items():
        out.J[name] = state.J[name].copy()
        out.J[name][problem.joints[name].calibrated] += dg[idx]
    for name, idx in lay.patterns.items():
        views = problem.pattern_views(name)
        out.B[views] = state.B[views] @ exp_increment(dg[idx])[None]
    if dl is not None and lay.n_local:
        loc = np.flatnonzero(lay.local_views)
        out.B[loc] = state.B[loc] @ exp_batch(dl[loc])
    return out
