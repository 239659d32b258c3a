"""Cross-checks of a config.yml beyond its own structure: the anchored sensor is a sensor, and
every link named by the config exists in the robot description (URDF, or xacro expanded with the
``xacro`` module when it is importable).
"""
import os
import xml.etree.ElementTree as ET

from .schema import DERIVED_KEYS, Checker, suggest, normalise
from ..errors import ConfigError, Problem

__all__ = ["check", "validate", "urdf_names"]


def urdf_names(path):
    """Link and joint names of a robot description.

    Parameters
    ----------
    path : str
        A ``.urdf`` (plain XML) or ``.xacro`` file.

    Returns
    -------
    (set of str, set of str) or None
        ``(links, joints)``; None for a xacro file when the ``xacro`` module is not importable.

    Raises
    ------
    ConfigError
        Missing file, XML that does not parse, xacro that does not expand (key ``description_file``).
    """
    if not os.path.isfile(path):
        raise ConfigError(Problem("description_file", f"file not found: {path}"))
    try:
        if path.endswith(".xacro"):
            try:
                import xacro
            except ImportError:
                return None
            root = ET.fromstring(xacro.process_file(path).toxml())
        else:
            root = ET.parse(path).getroot()
    except Exception as exc:  # ParseError, XacroException, ResourceNotFound, ...
        raise ConfigError(Problem("description_file", f"cannot read robot description {path}: {exc}"))
    links = {e.get("name") for e in root.iter("link")}
    joints = {e.get("name") for e in root.iter("joint") if e.get("name")}
    return links, joints


def _check_links(c, data, links, joints, where):
    def check(key, name, what="link"):
        names = links if what == "link" else joints
        if isinstance(name, str) and name and name not in names:
            c.add(key, f"{what} '{name}' is not in the robot description {where}{suggest(name, names)}")

    check("world_link", data.get("world_link"))
    for s, sensor in data.get("sensors", {}).items():
        for k in ("link", "parent_link", "child_link"):
            check(f"sensors.{s}.{k}", sensor.get(k))
    for n, pattern in data.get("calibration_patterns", {}).items():
        if isinstance(pattern, dict):  # the board's own frame is usually not in the description
            check(f"calibration_patterns.{n}.parent_link", pattern.get("parent_link"))
    for t, tf in data.get("additional_tfs", {}).items():
        for k in ("parent_link", "child_link"):
            check(f"additional_tfs.{t}.{k}", tf.get(k))
    if joints is not None:
        for j in data.get("joints", {}):
            check(f"joints.{j}", j, what="joint")


def check(raw, links=None, base_dir=None, msg_type_lookup=None, package_resolver=None):
    """Normalise and cross-check a parsed config: ``(data, problems)``; see :func:`validate`."""
    data, problems = normalise(raw, base_dir, msg_type_lookup, package_resolver)
    c = Checker(problems)
    anchored = data["anchored_sensor"]
    if isinstance(anchored, str) and anchored not in data["sensors"]:
        c.add("anchored_sensor", f"'{anchored}' is not a sensor{suggest(anchored, data['sensors'])}; "
                                 f"sensors: {', '.join(data['sensors']) or '(none)'}")
    joints = None
    where = "given"
    if links is None and data["description_path"]:
        try:
            names = urdf_names(data["description_path"])
        except ConfigError as exc:
            problems.extend(exc.problems)
            names = None
        if names:
            (links, joints), where = names, data["description_path"]
    if links is not None:
        _check_links(c, data, set(links), joints, where)
    return data, problems


def validate(data_or_raw, links=None, base_dir=None, msg_type_lookup=None, package_resolver=None):
    """Every problem of a config, at once.

    Parameters
    ----------
    data_or_raw : dict
        A parsed config.yml (version 2 or 3) or normalised data (``CalibrationConfig.data``).
    links : set of str, optional
        Link names of the robot description. Default: read from ``description_file`` when it
        resolves (a ``.urdf`` is parsed; a ``.xacro`` is expanded with the ``xacro`` module when
        importable, otherwise the link checks are skipped).
    base_dir, msg_type_lookup, package_resolver
        As for :func:`normalise`.

    Returns
    -------
    list of Problem
        Empty when the config is valid.
    """
    raw = data_or_raw
    if isinstance(raw, dict) and "description_path" in raw:  # normalised data: drop derived keys
        raw = {k: v for k, v in raw.items() if k not in DERIVED_KEYS}
        if base_dir is None:  # relative paths were resolved already; use the results
            for k in ("description", "bag"):
                if raw.get(k + "_file") and data_or_raw.get(k + "_path"):
                    raw[k + "_file"] = data_or_raw[k + "_path"]
        if raw.get("version") == 2:  # already in seconds: do not convert again
            raw["version"] = 3
    return check(raw, links, base_dir, msg_type_lookup, package_resolver)[1]
