"""Per-collection TF chains from a dataset's ``collections.<c>.transforms``. Pure numpy."""
import numpy as np

from ..geometry import matrix_from_trans_quat
from ..errors import DatasetError


def tf_matrix(entry, where):
    """(4, 4) from a ``{"trans": [x,y,z], "quat": [x,y,z,w]}`` entry; DatasetError if malformed."""
    try:
        trans = np.asarray(entry["trans"], dtype=float)
        quat = np.asarray(entry["quat"], dtype=float)
        if trans.shape != (3,) or not np.all(np.isfinite(trans)):
            raise ValueError(f"trans {entry['trans']!r}")
        return matrix_from_trans_quat(trans, quat)
    except (KeyError, TypeError, ValueError) as exc:
        raise DatasetError(f"{where}: expected trans [x,y,z] and quat [x,y,z,w], finite ({exc})") from exc


def chain_product(transforms, chain, where):
    """Product of a chain's transforms, (4, 4). ``chain`` is a list of ``"parent-child"`` keys."""
    T = np.eye(4)
    for key in chain:
        if key not in transforms:
            raise DatasetError(f"{where}: transform '{key}' is missing")
        T = T @ tf_matrix(transforms[key], f"{where}: transform '{key}'")
    return T


def split_chain(sensor, name):
    """``(before, after)`` key lists around the sensor's atomic transform in its chain.

    ``T_world_data = prod(before) @ T_atomic @ prod(after)``.
    """
    keys = [c["key"] if isinstance(c, dict) else str(c) for c in sensor.get("chain") or []]
    atomic = f"{sensor['calibration_parent']}-{sensor['calibration_child']}"
    if atomic not in keys:
        raise DatasetError(f"sensors.{name}.chain: does not contain the atomic transform '{atomic}' "
                           f"(chain is {keys})")
    i = keys.index(atomic)
    return keys[:i], keys[i + 1:], atomic


def path_from_world(transforms, world, frame, where):
    """Keys from ``world`` down to ``frame`` found by walking the transforms' parent links."""
    parent_of = {}
    for key, tf in transforms.items():
        child = tf.get("child") if isinstance(tf, dict) else None
        parent = tf.get("parent") if isinstance(tf, dict) else None
        if child is None or parent is None:
            parent, _, child = key.partition("-")
        parent_of[child] = (parent, key)
    keys, link, seen = [], frame, set()
    while link != world:
        if link not in parent_of or link in seen:
            raise DatasetError(f"{where}: no chain of transforms from '{world}' to '{frame}'")
        seen.add(link)
        link, key = parent_of[link]
        keys.append(key)
    return list(reversed(keys))
