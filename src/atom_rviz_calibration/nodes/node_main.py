"""The shared entry point of the back-end nodes: start, check ~config, build, spin."""
import rospy

from ..errors import AtomError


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
