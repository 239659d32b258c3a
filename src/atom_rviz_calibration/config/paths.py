"""Resolve the file references of a config.yml (``description_file``, ``bag_file``, ...).

Accepted forms (as ATOM documents them):

- absolute path: ``/home/user/ws/pkg/urdf/robot.urdf.xacro``
- ``file://`` URI: ``file:///home/user/...`` and ATOM's ``file://home/user/...`` (a missing
  leading slash is added)
- home and environment expansion: ``~/ws/...``, ``$VAR/...``, ``${VAR}/...``, ``$(VAR)/...``
  (an unset variable is an error naming it, never silently left in the path)
- ``$(find pkg)/rest`` (roslaunch / xacro style) and ``package://pkg/rest``
- a relative path: relative to ``base_dir`` (the config file's folder), else the working directory
"""
import os
import re
import xml.etree.ElementTree as ET

from ..errors import ConfigError, Problem

__all__ = ["resolve_path", "find_package"]

_VAR = re.compile(r"\$(?:\{([A-Za-z_]\w*)\}|\(([A-Za-z_]\w*)\)|([A-Za-z_]\w*))")
_FIND = re.compile(r"\$\(find\s+([^)\s]+)\)")


def find_package(name):
    """Return the folder of ROS package ``name``, or None when it is not found.

    Uses ``rospkg`` (a plain library; needs no ROS master) when importable, else scans
    ``ROS_PACKAGE_PATH`` for a ``package.xml`` whose ``<name>`` is ``name``.
    """
    try:
        import rospkg
    except ImportError:  # pragma: no cover - rospkg is installed on the target system
        return _scan_ros_package_path(name) or _own_source_tree(name)
    try:
        return rospkg.RosPack().get_path(name)
    except rospkg.ResourceNotFound:
        return _own_source_tree(name)


def _own_source_tree(name):
    """This package's source folder when ``name`` is this package and it runs from its sources
    (``src/<module>``) outside a ROS workspace, so its own demo files resolve; else None."""
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
    xml = os.path.join(root, "package.xml")
    return root if os.path.isfile(xml) and _package_xml_name(xml) == name else None


def _scan_ros_package_path(name, max_depth=5):
    for root in filter(None, os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep)):
        for folder, dirs, files in os.walk(root):
            depth = folder[len(root):].count(os.sep)
            dirs[:] = [d for d in dirs if not d.startswith(".")] if depth < max_depth else []
            if "package.xml" in files and _package_xml_name(os.path.join(folder, "package.xml")) == name:
                return folder
    return None


def _package_xml_name(path):
    try:
        return (ET.parse(path).getroot().findtext("name") or "").strip()
    except (ET.ParseError, OSError):
        return None


def _fail(key, text, message):
    raise ConfigError(Problem(key or "path", f"{message} (in {text!r})"))


def _package_dir(pkg, resolver, key, text):
    resolver = resolver or find_package
    try:
        folder = resolver(pkg)
    except Exception as exc:  # a resolver's own failure is reported, not swallowed
        _fail(key, text, f"ROS package '{pkg}' could not be located: {exc}")
    if not folder:
        _fail(key, text, f"ROS package '{pkg}' not found")
    return folder


def _expand_vars(text, key):
    missing = []

    def repl(match):
        name = next(g for g in match.groups() if g)
        if name not in os.environ:
            missing.append(name)
            return match.group(0)
        return os.environ[name]

    out = _VAR.sub(repl, text)
    if missing:
        names = ", ".join(f"${m}" for m in dict.fromkeys(missing))
        _fail(key, text, f"environment variable {names} is not set")
    return out


def resolve_path(text, base_dir=None, package_resolver=None, key=None):
    """Resolve a config file reference to an absolute, normalised path.

    Parameters
    ----------
    text : str
        The reference as written in config.yml (see the module docstring for the forms).
    base_dir : str, optional
        Folder that relative paths are relative to (the config file's folder).
        Default: the current working directory.
    package_resolver : callable, optional
        ``pkg_name -> folder or None``; default :func:`find_package`.
    key : str, optional
        Config key the reference came from, used to name it in errors.

    Returns
    -------
    str
        Absolute path. Whether the file exists is not checked.

    Raises
    ------
    ConfigError
        Empty text, unset environment variable, unknown ROS package.
    """
    if not isinstance(text, str) or not text.strip():
        _fail(key, text, "expected a non-empty path")
    text = text.strip()
    if text.startswith("package://"):
        rest = text[len("package://"):]
        pkg, _, sub = rest.partition("/")
        if not pkg:
            _fail(key, text, "package:// URI without a package name")
        path = os.path.join(_package_dir(pkg, package_resolver, key, text), _expand_vars(sub, key))
        return os.path.normpath(path)
    path = text
    if path.startswith("file://"):
        path = path[len("file://"):]
        if not path.startswith(("/", "~", "$")):
            path = "/" + path  # ATOM's "file://home/user/..." form
    path = _FIND.sub(lambda m: _package_dir(m.group(1), package_resolver, key, text), path)
    path = os.path.expanduser(_expand_vars(path, key))
    if not os.path.isabs(path):
        path = os.path.join(base_dir or os.getcwd(), path)
    return os.path.normpath(path)
