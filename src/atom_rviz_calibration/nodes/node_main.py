"""What the back-end nodes share: loading ~config with the master's help, and start / build / spin."""
import os

import rospy

from ..config import load_config
from ..errors import AtomError

__all__ = ["load_node_config", "run_node"]


def load_node_config(path, ask_master=True):
    """The validated, normalised config (``CalibrationConfig.data``) for a node.

    A sensor without ``modality`` (version-2 files) gets it from its topic's type on the master.

    Raises
    ------
    ConfigError
        Listing every problem (unreadable file, invalid keys, ...).
    """
    def msg_type(topic):
        try:
            return dict(rospy.get_published_topics()).get(topic)
        except Exception:  # no master: the config must then state the modality
            return None
    return load_config(os.path.expanduser(path), msg_type_lookup=msg_type if ask_master else None).check().data


def run_node(name, node_class):
    """Run ``node_class()`` as ROS node ``name`` until shutdown; returns the exit code.

    A missing ``~config`` parameter or an :class:`AtomError` while building the node (bad config,
    missing description, ...) is logged as fatal with its message, and the exit code is 1.
    """
    rospy.init_node(name)
    if not rospy.has_param("~config"):
        rospy.logfatal("%s: parameter ~config (path to the calibration config.yml) is not set", name)
        return 1
    try:
        node_class()
    except AtomError as exc:
        rospy.logfatal("%s: %s", name, exc)
        return 1
    rospy.spin()
    return 0
