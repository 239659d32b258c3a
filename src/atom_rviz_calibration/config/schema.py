"""The config.yml schema: normalise a parsed file to the version-3 form, collecting every problem.

:func:`normalise` checks structure and types while converting (unknown / missing keys, wrong
types, out-of-range numbers); :mod:`.crosscheck` adds the cross-checks (anchored sensor,
links present in the robot description). Problem keys are dotted keys of the *normalised* form, so a
version-2 file's singular ``calibration_pattern.size`` is reported as
``calibration_patterns.pattern_1.size`` (the name the panel and the save changes use).
"""
from .checker import Checker, describe, is_number, suggest
from .names import sensor_name_problem
from .paths import resolve_path
from .pattern_schema import ARUCO_DICTIONARIES, check_pattern
from ..errors import ConfigError, Problem

__all__ = ["normalise", "infer_modality", "plain", "suggest", "Checker", "MODALITIES", "IMAGE_MODALITIES",
           "LIDAR_MODALITIES", "MSG_TYPES", "PATTERN_TYPES", "ARUCO_DICTIONARIES", "schema_lists", "V2_PATTERN_NAME"]

MODALITIES = ("rgb", "depth", "lidar3d", "lidar2d")
#: The ROS message type (sensor_msgs) each modality's topic carries.
MSG_TYPES = {"rgb": "Image", "depth": "Image", "lidar3d": "PointCloud2", "lidar2d": "LaserScan"}
IMAGE_MODALITIES = tuple(m for m in MODALITIES if MSG_TYPES[m] == "Image")  # cameras (rgb, depth)
LIDAR_MODALITIES = tuple(m for m in MODALITIES if MSG_TYPES[m] != "Image")  # scanners (3D, 2D)
PATTERN_TYPES = ("chessboard", "charuco")
V2_PATTERN_NAME = "pattern_1"
JOINT_PARAMS = ("origin_x", "origin_y", "origin_z", "origin_roll", "origin_pitch", "origin_yaw",
                "position_bias")
TOP_KEYS = ("description_file", "bag_file", "world_link", "sensors", "additional_tfs", "joints",
            "calibration_patterns", "calibration_pattern", "anchored_sensor",
            "max_duration_between_msgs", "package_name", "version")
SENSOR_KEYS = ("link", "parent_link", "child_link", "topic_name", "modality", "throttle")
DERIVED_KEYS = ("description_path", "bag_path")  # present in normalised data, not in files
#: Lowest accepted ``throttle`` (Hz): slower, a sensor's newest label is too old for any collection.
MIN_THROTTLE = 0.1


# Name fragments -> modality, tried in this order ("camera/depth/image" is depth, not rgb).
_NAME_HINTS = (("depth", ("depth",)),
               ("lidar3d", ("points", "cloud", "velodyne", "lidar3d", "3dlidar", "ouster")),
               ("lidar2d", ("scan", "laser", "lidar2d", "2dlidar")),
               ("rgb", ("image", "rgb", "camera")))
_MSG_TYPES = {t: m for m, t in MSG_TYPES.items() if t != "Image"}  # a message type only one modality uses


def schema_lists():
    """The lists a config editor offers: ``{"modalities", "pattern_types", "dictionaries"}``."""
    return {"modalities": list(MODALITIES), "pattern_types": list(PATTERN_TYPES),
            "dictionaries": list(ARUCO_DICTIONARIES)}


def plain(value):
    """Convert ruamel.yaml round-trip objects to plain Python (dict, list, str, int, float, bool)."""
    if isinstance(value, dict):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, bool) or value is None:
        return value
    if isinstance(value, int):
        return int(value)
    if isinstance(value, float):
        return float(value)
    if isinstance(value, str):
        return str(value)
    return value


def infer_modality(sensor, msg_type_lookup=None):
    """Guess a sensor's modality: from its topic's message type, else from topic and link names.

    Parameters
    ----------
    sensor : dict
        Has ``topic_name`` and ``link`` (either may be missing).
    msg_type_lookup : callable, optional
        ``topic -> "sensor_msgs/Image" | ... | None`` (ROS nodes pass one querying the master).

    Returns
    -------
    (str or None, str)
        The modality (None when unknown) and a note explaining a failed lookup ("" otherwise).
    """
    topic, link = str(sensor.get("topic_name") or ""), str(sensor.get("link") or "")
    note = ""
    if msg_type_lookup is not None and topic:
        try:
            msg_type = msg_type_lookup(topic)
        except Exception as exc:  # no master, etc.: fall back to names, and say so
            msg_type, note = None, f"; looking up the message type of {topic} failed: {exc}"
        if msg_type:
            short = str(msg_type).rsplit("/", 1)[-1]
            if short in ("Image", "CompressedImage"):
                return ("depth" if "depth" in (topic + link).lower() else "rgb"), note
            if short in _MSG_TYPES:
                return _MSG_TYPES[short], note
    for text in (topic.lower(), link.lower()):
        for modality, hints in _NAME_HINTS:
            if any(h in text for h in hints):
                return modality, note
    return None, note


def _sensor(c, name, raw, msg_type_lookup):
    p = f"sensors.{name}."
    if not isinstance(raw, dict):
        c.add(f"sensors.{name}", f"expected a mapping of {', '.join(SENSOR_KEYS)}, got {describe(raw)}")
        raw = {}
    c.unknown(raw, SENSOR_KEYS, p)
    out = {k: c.frame(raw, k, p + k) for k in ("link", "parent_link", "child_link")}
    out["topic_name"] = c.topic(raw, "topic_name", p + "topic_name")
    modality = raw.get("modality")
    if modality is None or modality == "":
        modality, note = infer_modality(raw, msg_type_lookup)
        if modality is None:
            c.add(p + "modality", "cannot be inferred from the topic's message type or the topic/link "
                                  f"names{note}; set it to one of: {', '.join(MODALITIES)}")
    elif modality not in MODALITIES:
        c.add(p + "modality", f"unknown modality {describe(modality)}; expected one of: {', '.join(MODALITIES)}")
    out["modality"] = modality
    rate = out["throttle"] = c.number(raw, "throttle", p + "throttle", required=False, minimum=0, strict=True)
    if isinstance(rate, float) and 0 < rate < MIN_THROTTLE:
        c.add(p + "throttle", f"{rate:g} Hz would label the sensor once every {1 / rate:.3g} s; expected at "
                              f"least {MIN_THROTTLE:g} Hz (or no throttle)")
    return out


def _links_section(c, section, raw, fields):
    out = {}
    for name, entry in raw.items():
        p = f"{section}.{name}"
        if not isinstance(entry, dict):
            c.add(p, f"expected a mapping with {', '.join(fields)}, got {describe(entry)}")
            continue
        c.unknown(entry, fields, p + ".")
        out[str(name)] = plain(entry)
    return out


def _additional_tfs(c, raw):
    out = _links_section(c, "additional_tfs", raw, ("parent_link", "child_link"))
    for name, entry in out.items():
        for k in ("parent_link", "child_link"):
            c.frame(entry, k, f"additional_tfs.{name}.{k}")
    return out


def _joints(c, raw):
    out = _links_section(c, "joints", raw, ("params_to_calibrate",))
    for name, entry in out.items():
        params = entry.get("params_to_calibrate")
        key = f"joints.{name}.params_to_calibrate"
        if not isinstance(params, list) or any(q not in JOINT_PARAMS for q in params):
            c.add(key, f"expected a list drawn from {', '.join(JOINT_PARAMS)}, got {describe(params)}")
    return out


def _path(c, value, key, base_dir, package_resolver):
    if not isinstance(value, str) or not value:
        return None
    try:
        return resolve_path(value, base_dir, package_resolver, key=key)
    except ConfigError as exc:
        c.problems.extend(exc.problems)
        return None


def _form(c, raw):
    has_v2, has_v3 = "calibration_pattern" in raw, "calibration_patterns" in raw
    if has_v2 and has_v3:
        c.add("calibration_pattern", "both calibration_pattern (version 2) and calibration_patterns "
                                     "(version 3) are set; keep only one")
    version = raw.get("version", 2 if has_v2 and not has_v3 else 3)
    if not is_number(version) or version not in (2, 3):
        c.add("version", f"expected 2 or 3, got {describe(version)}")
        version = 3
    version = int(version)
    if version == 3 and has_v2 and not has_v3:
        c.add("calibration_pattern", "version 3 files use calibration_patterns: {<name>: {...}}")
    return version, has_v2 and not has_v3


def normalise(raw, base_dir=None, msg_type_lookup=None, package_resolver=None):
    """Convert a parsed config (version 2 or 3) to the normalised version-3 dict.

    Parameters
    ----------
    raw : dict
        The parsed YAML (a ruamel CommentedMap, or plain dict).
    base_dir : str, optional
        Folder that relative paths are relative to (the config file's folder).
    msg_type_lookup : callable, optional
        ``topic -> message type or None``, tried first to infer a missing modality.
    package_resolver : callable, optional
        ``pkg -> folder or None`` for ``package://`` paths.

    Returns
    -------
    (dict, list of Problem)
        The normalised data (see :mod:`atom_rviz_calibration.config.file`) and the problems found.
        A value with a problem is kept as written (None when missing).
    """
    problems = []
    c = Checker(problems)
    if not isinstance(raw, dict):
        raise ConfigError(Problem("config", f"expected a mapping at the top level, got {describe(raw)}"))
    raw = plain(raw)  # ruamel scalars (quoted strings, ScalarFloat) -> str, float, ...
    c.unknown(raw, TOP_KEYS, "")
    version, singular = _form(c, raw)
    data = {"version": version}
    data["description_file"] = c.string(raw, "description_file", "description_file")
    data["description_path"] = _path(c, data["description_file"], "description_file", base_dir,
                                     package_resolver)
    data["bag_file"] = c.string(raw, "bag_file", "bag_file", required=False)
    data["bag_path"] = _path(c, data["bag_file"], "bag_file", base_dir, package_resolver)
    data["world_link"] = c.frame(raw, "world_link", "world_link")
    data["anchored_sensor"] = c.string(raw, "anchored_sensor", "anchored_sensor", required=False)
    duration = c.number(raw, "max_duration_between_msgs", "max_duration_between_msgs", minimum=0)
    if is_number(duration) and version == 2:
        duration = duration / 1000.0  # version 2 writes milliseconds
    data["max_duration_between_msgs"] = duration
    data["package_name"] = c.string(raw, "package_name", "package_name", required=False)
    sensors = c.mapping(raw, "sensors", "sensors")
    if "sensors" in raw and isinstance(raw["sensors"], dict) and not sensors:
        c.add("sensors", "expected at least one sensor")
    data["sensors"] = {str(n): _sensor(c, n, s, msg_type_lookup) for n, s in sensors.items()}
    for name in data["sensors"]:
        why = sensor_name_problem(name)
        if why:
            c.add(f"sensors.{name}", why)
    if singular:
        patterns = {V2_PATTERN_NAME: c.mapping(raw, "calibration_pattern",
                                                f"calibration_patterns.{V2_PATTERN_NAME}")}
    else:
        patterns = c.mapping(raw, "calibration_patterns", "calibration_patterns")
        if "calibration_patterns" in raw and isinstance(raw["calibration_patterns"], dict) and not patterns:
            c.add("calibration_patterns", "expected at least one pattern")
    data["calibration_patterns"] = {str(n): check_pattern(c, n, p, PATTERN_TYPES) for n, p in patterns.items()}
    data["additional_tfs"] = _additional_tfs(c, c.mapping(raw, "additional_tfs", "additional_tfs", required=False))
    data["joints"] = _joints(c, c.mapping(raw, "joints", "joints", required=False))
    return data, problems
