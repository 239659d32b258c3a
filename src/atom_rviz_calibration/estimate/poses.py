"""Initial-estimate state: the atomic transform of every calibrated sensor, edited by hand.

Pure Python (numpy + geometry); never imports rospy. The node ``nodes/set_initial_estimate.py``
wraps a :class:`SensorPoses` with interactive markers, services and a TF broadcaster.

Frames: the atomic transform of sensor ``s`` is ``T_parent_child`` (4, 4) of the URDF joint that
joins the config's ``sensors.<s>.parent_link`` to ``sensors.<s>.child_link``; metres, radians.
"""
import os
import xml.etree.ElementTree as ET

import numpy as np

from ..geometry import matrix_from_trans_quat, trans_quat_from_matrix
from ..errors import InitialEstimateError, UrdfError
from ..fileio import atomic_write_text
from ..geometry import update_joint_origins_text

#: Largest accepted | |q| - 1 | of a pose update's quaternion (RViz sends unit quaternions).
QUAT_NORM_TOLERANCE = 1e-2
#: Largest accepted translation component of a pose update, metres (guards against garbage).
MAX_TRANSLATION = 1e4


def pose_from_msg_values(trans, quat, what="pose", current=None):
    """Validate a pose (as it arrives from a message) and return ``T`` (4, 4).

    Parameters
    ----------
    trans : sequence of 3 floats, metres
    quat : sequence of 4 floats ``[x, y, z, w]``; must be unit within :data:`QUAT_NORM_TOLERANCE`
    what : str
        Named in the error message.
    current : ndarray (4, 4), optional
        The pose being replaced. With it, a quaternion that is all zeros, or that has ``w = 0``
        and is not unit (ATOM's panel writes roll / pitch / yaw into x / y / z and leaves w at 0),
        moves the translation only: ``T`` keeps ``current``'s rotation (see
        :func:`rotation_kept_warning`).

    Raises
    ------
    InitialEstimateError
        If a value is not finite, the quaternion is not unit, or the translation is absurd.
    """
    t = np.asarray(trans, dtype=float).reshape(-1)
    q = np.asarray(quat, dtype=float).reshape(-1)
    if t.shape != (3,) or q.shape != (4,):
        raise InitialEstimateError(f"{what}: expected 3 translation and 4 quaternion values, "
                                   f"got {t.size} and {q.size}")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(q))):
        raise InitialEstimateError(f"{what}: not finite (translation {t.tolist()}, quaternion {q.tolist()})")
    if np.any(np.abs(t) > MAX_TRANSLATION):
        raise InitialEstimateError(f"{what}: translation {t.tolist()} m exceeds {MAX_TRANSLATION} m")
    n = float(np.linalg.norm(q))
    if current is not None and keeps_rotation(q):
        T = np.array(current, dtype=float)
        T[:3, 3] = t
        return T
    if abs(n - 1.0) > QUAT_NORM_TOLERANCE:
        raise InitialEstimateError(f"{what}: quaternion norm is {n:.4g}, expected 1 "
                                   f"(tolerance {QUAT_NORM_TOLERANCE})")
    return matrix_from_trans_quat(t, q / n)


def keeps_rotation(quat):
    """Whether a pose update's quaternion ``[x, y, z, w]`` is no rotation and so leaves the current
    one: all zeros, or ``w = 0`` with a norm that is not 1 (ATOM's panel sends roll / pitch / yaw in
    x / y / z and w = 0). A unit quaternion with w = 0 is a half-turn and is applied."""
    q = np.asarray(quat, dtype=float).reshape(-1)
    return q.shape == (4,) and bool(np.all(np.isfinite(q))) and q[3] == 0.0 \
        and abs(float(np.linalg.norm(q)) - 1.0) > QUAT_NORM_TOLERANCE


def rotation_kept_warning(sensor, quat):
    """The warning of a pose update whose rotation was not applied (see :func:`keeps_rotation`)."""
    q = [float(v) for v in np.asarray(quat, dtype=float).reshape(-1)]
    kind = "is all zeros" if not any(q) else f"has w = 0 and norm {np.linalg.norm(q):.4g}"
    return (f"sensor '{sensor}': the pose's quaternion {q} {kind} (not a rotation): moved to the new translation, "
            "kept the current rotation")


class AtomicJoint:
    """One calibrated sensor's editable joint.

    Attributes
    ----------
    sensor, joint, parent, child : str
        Sensor name, URDF joint name, ``parent_link``, ``child_link``.
    modality : str
    link : str
        The sensor's data frame (config ``link``).
    """

    def __init__(self, sensor, joint, parent, child, modality, link):
        self.sensor, self.joint, self.parent, self.child = sensor, joint, parent, child
        self.modality, self.link = modality, link


class SensorPoses:
    """Current, initial and last-saved atomic transforms of every non-anchored sensor.

    Parameters
    ----------
    robot : urdf.Robot
        The parsed (nominal) description.
    sensors : dict
        ``calibration config .sensors`` ({name: {link, parent_link, child_link, modality, ...}}).
    anchored_sensor : str or None
        Gets no entry (its pose fixes the gauge and is never edited).

    Raises
    ------
    InitialEstimateError
        If a sensor's ``parent_link`` and ``child_link`` are not joined by one URDF joint.
    """

    def __init__(self, robot, sensors, anchored_sensor=None):
        self.robot = robot
        self.joints = {}
        self._current, self._saved = {}, {}
        for name, s in sensors.items():
            if name == anchored_sensor:
                continue
            try:
                j = robot.joint_between(s["parent_link"], s["child_link"])
            except UrdfError as exc:
                raise InitialEstimateError(f"sensor '{name}': {exc}") from exc
            self.joints[name] = AtomicJoint(name, j.name, j.parent, j.child, s.get("modality"), s.get("link", j.child))
            self._current[name] = np.array(j.origin, dtype=float)
            self._saved[name] = np.array(j.origin, dtype=float)

    @property
    def sensors(self):
        """Names of the editable sensors, in config order."""
        return list(self.joints)

    def _require(self, sensor):
        if sensor not in self.joints:
            raise InitialEstimateError(f"unknown sensor '{sensor}' (editable sensors: {', '.join(self.joints) or 'none'})")

    def pose(self, sensor):
        """Current ``T_parent_child`` (4, 4) of ``sensor`` (a copy)."""
        self._require(sensor)
        return self._current[sensor].copy()

    def saved_pose(self, sensor):
        """Last saved (or initial) ``T_parent_child`` (4, 4) of ``sensor``."""
        self._require(sensor)
        return self._saved[sensor].copy()

    def set_pose(self, sensor, T):
        """Set ``sensor``'s atomic transform to ``T`` (4, 4)."""
        self._require(sensor)
        T = np.asarray(T, dtype=float)
        if T.shape != (4, 4) or not np.all(np.isfinite(T)):
            raise InitialEstimateError(f"sensor '{sensor}': pose must be a finite (4, 4) matrix")
        self._current[sensor] = T.copy()

    def set_pose_values(self, sensor, trans, quat, frame_id=None):
        """Validated update from message values (see :func:`pose_from_msg_values`).

        ``frame_id``, when given and not empty, must be the sensor's ``parent_link``. A quaternion
        that is no rotation (all zeros, or w = 0 and not unit: :func:`keeps_rotation`) moves the
        translation and keeps the current rotation.

        Returns
        -------
        str or None
            A warning to show when the rotation was kept, else None.
        """
        self._require(sensor)
        j = self.joints[sensor]
        if frame_id and frame_id.lstrip("/") != j.parent:
            raise InitialEstimateError(f"sensor '{sensor}': pose is in frame '{frame_id}', expected '{j.parent}'")
        self.set_pose(sensor, pose_from_msg_values(trans, quat, f"sensor '{sensor}' pose", self._current[sensor]))
        return rotation_kept_warning(sensor, quat) if keeps_rotation(quat) else None

    def reset(self, sensor):
        """Restore ``sensor``'s last saved pose."""
        self._require(sensor)
        self._current[sensor] = self._saved[sensor].copy()

    def reset_all(self):
        """Restore every sensor's last saved pose."""
        for s in self.joints:
            self.reset(s)

    def mark_saved(self):
        """Make the current poses the ones Reset restores."""
        self._saved = {s: T.copy() for s, T in self._current.items()}

    def transforms(self):
        """``[(parent, child, trans (3,), quat (4,) [x, y, z, w])]`` of every editable sensor."""
        out = []
        for s, j in self.joints.items():
            t, q = trans_quat_from_matrix(self._current[s])
            out.append((j.parent, j.child, t, q))
        return out

    def origins_by_joint(self):
        """``{joint name: T (4, 4)}`` of the current poses."""
        return {j.joint: self._current[s].copy() for s, j in self.joints.items()}


def default_output_path(description_path):
    """``<dir>/<name>_initial_estimate.urdf[.xacro]`` next to the description file."""
    folder, base = os.path.split(os.path.abspath(os.path.expanduser(description_path)))
    for ext in (".urdf.xacro", ".xacro", ".urdf"):
        if base.endswith(ext):
            return os.path.join(folder, base[:-len(ext)] + "_initial_estimate" + ext)
    return os.path.join(folder, base + "_initial_estimate.urdf")


def save_initial_estimate(poses, description_text, output_path, expanded_urdf=None, source="<description>"):
    """Write the description with only the atomic joints' origins changed, atomically.

    Parameters
    ----------
    poses : SensorPoses
    description_text : str
        The original URDF or xacro source (every other byte is kept).
    output_path : str
    expanded_urdf : str, optional
        The expanded URDF; used as the base when a joint is not written literally in a xacro
        (e.g. comes from a macro). The output then gets a ``.urdf`` suffix.
    source : str
        Named in error messages.

    Returns
    -------
    str
        The path written (may differ from ``output_path`` in the macro fallback case).

    Raises
    ------
    InitialEstimateError
        If the origins cannot be edited, or the file cannot be written.
    """
    origins = poses.origins_by_joint()
    try:
        text = update_joint_origins_text(description_text, origins, source=source)
    except UrdfError as exc:
        if expanded_urdf is None:
            raise InitialEstimateError(str(exc)) from exc
        text = update_joint_origins_text(expanded_urdf, origins, source=f"{source} (expanded)")
        if output_path.endswith(".xacro"):
            output_path = output_path[:-len(".xacro")]
            if not output_path.endswith(".urdf"):
                output_path += ".urdf"
    try:
        atomic_write_text(output_path, text)
    except OSError as exc:
        raise InitialEstimateError(f"cannot write the initial estimate to '{output_path}': {exc}") from exc
    return output_path


def floating_description(urdf_text, joint_names):
    """The URDF with the named joints made ``floating``, for robot_state_publisher.

    robot_state_publisher does not publish floating joints, so the atomic transforms that
    set_initial_estimate broadcasts on /tf are never contradicted by static ones.

    Raises
    ------
    InitialEstimateError
        If the text is not URDF or a joint is missing.
    """
    try:
        root = ET.fromstring(urdf_text)
    except ET.ParseError as exc:
        raise InitialEstimateError(f"robot description is not valid XML: {exc}") from exc
    found = set()
    for el in root.findall("joint"):
        if el.get("name") in joint_names:
            el.set("type", "floating")
            for tag in ("axis", "limit", "dynamics", "mimic", "safety_controller", "calibration"):
                for sub in el.findall(tag):
                    el.remove(sub)
            found.add(el.get("name"))
    missing = sorted(set(joint_names) - found)
    if missing:
        raise InitialEstimateError(f"robot description has no joint(s) {', '.join(missing)}")
    return ET.tostring(root, encoding="unicode")
