"""The demo's ground truth: true atomic transforms, their offsets from nominal, true pattern poses."""
import numpy as np

from ..dataset import collection_key
from ..geometry import rotation_angle, trans_quat_from_matrix
from . import robot

__all__ = ["pose_json", "ground_truth"]


def pose_json(T):
    """A pose (4, 4) as JSON: ``{"trans", "quat" [x, y, z, w], "matrix"}`` (metres)."""
    t, q = trans_quat_from_matrix(T)
    return {"trans": [float(v) for v in t], "quat": [float(v) for v in q],
            "matrix": [[float(v) for v in row] for row in T]}


def ground_truth(sim, stops, seed, labels, image_noise, range_noise, pixel_noise):
    """The ``ground_truth.json`` content: true atomic transforms, offsets, true pattern poses."""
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
            "pixel_intensity_noise": pixel_noise, "pattern": "pattern_1", "pattern_type": sim.pattern.type,
            "true_urdf": "true.urdf", "nominal_urdf": "nominal.urdf", "sensors": sensors,
            "collections": {collection_key(i): {"kind": st.kind, "T_world_pattern": pose_json(st.T_world_pattern)}
                            for i, st in enumerate(stops)}}
