"""The names a config.yml holds: ROS topic names (ROS graph-name rules) and TF frame names.

Pure Python (no rosgraph import); the rules are those of ``rosgraph.names.is_legal_name`` and
tf2's frame ids, stated in words so a message can say what is wrong.
"""
import re

__all__ = ["topic_problem", "frame_problem", "sensor_name_problem", "MAX_NAME_LENGTH"]

MAX_NAME_LENGTH = 256  # far above any real topic or frame; stops megabyte "names" early
_GRAPH_NAME = re.compile(r"[~/A-Za-z][\w/]*", re.ASCII)
_FRAME_NAME = re.compile(r"[^\s\x00-\x1f\x7f]+")
_SENSOR_NAME = re.compile(r"[A-Za-z0-9_]+", re.ASCII)


def _short(text, limit=60):
    return repr(text) if len(text) <= limit else repr(text[:limit - 3] + "...")


def topic_problem(name):
    """Why ``name`` is not a usable ROS topic name, or None when it is.

    A ROS 1 graph name starts with a letter or ``/``, then holds only letters, digits, ``_`` and
    ``/``; ``//`` and a trailing ``/`` are not allowed. A private name (``~x``) is refused too:
    each node would resolve it inside its own namespace.
    """
    if len(name) > MAX_NAME_LENGTH:
        return f"{_short(name)} is {len(name)} characters long; a topic name has at most {MAX_NAME_LENGTH}"
    if name.startswith("~"):
        return (f"{_short(name)} is a private name: every node would resolve it in its own namespace; "
                "use a global name such as '/camera/image_raw'")
    if not _GRAPH_NAME.fullmatch(name) or "//" in name or (name.endswith("/") and name != "/") or name == "/":
        return (f"{_short(name)} is not a valid ROS topic name: it must start with a letter or '/' and hold "
                "only letters, digits, '_' and '/' (no '//', no trailing '/'), e.g. '/camera/image_raw'")
    return None


def frame_problem(name):
    """Why ``name`` is not a usable TF frame (link) name, or None when it is.

    tf2 refuses frame ids that start with ``/``; whitespace and control characters never name a
    URDF link.
    """
    if len(name) > MAX_NAME_LENGTH:
        return f"{_short(name)} is {len(name)} characters long; a frame name has at most {MAX_NAME_LENGTH}"
    if name.startswith("/"):
        return f"{_short(name)}: tf2 frame names cannot start with '/' (write {_short(name.lstrip('/'))})"
    if not _FRAME_NAME.fullmatch(name):
        return f"{_short(name)} is not a frame name: it holds whitespace or control characters"
    return None


def sensor_name_problem(name):
    """Why ``name`` cannot name a sensor, or None: the nodes put it into topic and service names
    (``/collect_data/<name>/labelled``), so only letters, digits and ``_`` work."""
    if len(name) > MAX_NAME_LENGTH or not _SENSOR_NAME.fullmatch(name):
        return (f"sensor name {_short(name)} is used in ROS topic and service names (/collect_data/<name>/labelled): "
                "use only letters, digits and '_'")
    return None
