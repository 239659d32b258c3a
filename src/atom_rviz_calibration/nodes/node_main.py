"""What the back-end nodes share: loading ~config with the master's help, reading their
parameters, and start / build / spin."""
import math
import os

import rospy

from ..config import load_config
from ..errors import AtomError, ConfigError, ParameterError, Problem

__all__ = ["load_node_config", "param", "path_param", "run_node", "EXIT_BAD_INPUT", "EXIT_INTERNAL"]

EXIT_BAD_INPUT, EXIT_INTERNAL = 2, 3


def load_node_config(path, ask_master=True):
    """The validated, normalised config (``CalibrationConfig.data``) for a node.

    A sensor without ``modality`` (version-2 files) gets it from its topic's type on the master.

    Raises
    ------
    ConfigError
        Listing every problem (unreadable file, invalid keys, ...).
    """
    if not isinstance(path, str) or not path or "\x00" in path:
        raise ConfigError(Problem("~config", f"expected the path of a config.yml, got {path!r}"))

    def msg_type(topic):
        try:
            return dict(rospy.get_published_topics()).get(topic)
        except Exception:  # no master: the config must then state the modality
            return None
    return load_config(os.path.expanduser(path), msg_type_lookup=msg_type if ask_master else None).check().data


def param(name, default, minimum=None, unit=""):
    """The number in ROS parameter ``name`` (``default`` when unset): finite and >= ``minimum``.

    Raises
    ------
    ParameterError
        Not a number, not finite, or below ``minimum`` (naming the parameter).
    """
    value = rospy.get_param(name, default)
    ok = isinstance(value, (int, float)) and not isinstance(value, bool)
    try:
        ok = ok and math.isfinite(value) and (minimum is None or value >= minimum)
    except OverflowError:
        ok = False
    if not ok:
        bound = f" >= {minimum:g}" if minimum is not None else ""
        raise ParameterError(f"parameter {name}: expected a finite number{bound}{' ' + unit if unit else ''}, "
                             f"got {value!r}")
    return float(value)


def path_param(name, default):
    """The path in ROS parameter ``name`` (``~`` expanded), or ``default`` when unset or empty.

    Raises
    ------
    ParameterError
        Not a string, or holding a NUL character.
    """
    value = rospy.get_param(name, "")
    if value in ("", None):
        value = default
    if not isinstance(value, str) or "\x00" in value:
        raise ParameterError(f"parameter {name}: expected a path, got {value!r}")
    return os.path.expanduser(value)


def run_node(name, node_class):
    """Run ``node_class()`` as ROS node ``name`` until shutdown; returns the exit code.

    A missing ``~config`` parameter or an :class:`AtomError` while building the node (bad config,
    missing description, bad parameter, unusable output folder, ...) is logged as fatal in one
    line with its message: exit code 2. Any other failure while building is a bug: one fatal line
    (the trace at debug level), exit code 3.
    """
    rospy.init_node(name)
    if not rospy.has_param("~config"):
        rospy.logfatal("%s: parameter ~config (path to the calibration config.yml) is not set", name)
        return EXIT_BAD_INPUT
    try:
        node_class()
    except AtomError as exc:
        rospy.logfatal("%s: %s", name, str(exc).replace("\n", "; "))
        return EXIT_BAD_INPUT
    except Exception as exc:  # noqa: BLE001 - a bug: still one line, the trace for a report
        import traceback  # noqa: PLC0415
        rospy.logdebug("%s: start-up failed:\n%s", name, traceback.format_exc())
        rospy.logfatal("%s: start-up failed (a bug, please report it): %s: %s", name, type(exc).__name__, exc)
        return EXIT_INTERNAL
    rospy.spin()
    return 0


def publish_sensor_params(cfg):
    """Put the config's sensors on the parameter server as ``/sensors/<name>/<key>`` (the keys
    with a value): the original ATOM RViz panel lists the sensors from there. Failures are logged."""
    sensors = {name: {k: v for k, v in (entry or {}).items() if isinstance(v, (str, int, float)) and not
                      isinstance(v, bool)} for name, entry in (cfg.get("sensors") or {}).items()}
    try:
        rospy.set_param("/sensors", sensors)
    except Exception as exc:  # noqa: BLE001 - a master that refuses is not fatal for this node
        rospy.logwarn("could not put the sensors on the parameter server (/sensors): %s", exc)

