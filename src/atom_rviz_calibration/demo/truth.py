"""The demo's ground truth: true atomic transforms, their offsets from nominal, true pattern poses."""
import numpy as np

from ..dataset import collection_key
from ..geometry import rotation_angle, trans_quat_from_matrix, xyz_rpy_from_matrix
from . import robot

__all__ = ["pose_json", "ground_truth"]


def pose_json(T):
    """A pose (4, 4) as JSON: ``{"trans", "quat" [x, y, z, w], "matrix"}`` (metres)."""
    t, q = trans_quat_from_matrix(T)
    return {"trans": [float(v) for v in t], "quat": [float(v) for v in q],
            "matrix": [[float(v) for v in row] for row in T]}


def _joints(sim):
    """Every moving joint's true origin (``xyz``, ``rpy``) and position bias."""
    out = {}
    for name in sim.true.moving_joints():
        xyz, rpy = xyz_rpy_from_matrix(sim.true.joints[name].origin)
        out[name] = {"origin": {"xyz": [float(v) for v in xyz], "rpy": [float(v) for v in rpy]},
                     "position_bias": float(sim.biases.get(name, 0.0))}
    return out


def ground_truth(sim, stops, seed, labels, image_noise, range_noise, pixel_noise, additional=None, depth_noise=None):
    """The ``ground_truth.json`` content: true atomic transforms, offsets, true pattern poses, every
    moving joint's true origin and position bias, the additional transforms ``additional``
    ({name: joint}) true poses, and the noise levels (``depth_noise``: the depth camera's sigma at
    1 m, metres)."""
    sensors = {}
    offsets = robot.atomic_offsets(seed)
    for s, joint in robot.ATOMIC_JOINTS.items():
        j = sim.true.joints[joint]
        off = offsets[s]
        sensors[s] = {"joint": joint, "parent": j.parent, "child": j.child, "true": pose_json(j.origin),
                      "nominal": pose_json(sim.nominal.joints[joint].origin), "offset": pose_json(off),
                      "offset_translation_m": float(np.linalg.norm(off[:3, 3])),
                      "offset_rotation_deg": float(np.degrees(rotation_angle(off)))}
    return {"seed": seed, "labels": labels, "image_noise_px": image_noise, "range_noise_m": range_noise,
            "depth_noise_at_1m_m": depth_noise,
            "pixel_intensity_noise": pixel_noise, "pattern": "pattern_1", "pattern_type": sim.pattern.type,
            "true_urdf": "true.urdf", "nominal_urdf": "nominal.urdf", "sensors": sensors,
            "collections": {collection_key(i): {"kind": st.kind, "T_world_pattern": pose_json(st.T_world_pattern)}
                            for i, st in enumerate(stops)},
            "joints": _joints(sim),
            "additional_tfs": {name: {"joint": j, "true": pose_json(sim.true.joints[j].origin),
                                      "nominal": pose_json(sim.nominal.joints[j].origin)}
                               for name, j in (additional or {}).items()}}
