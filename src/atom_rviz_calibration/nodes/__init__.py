"""The ROS nodes: thin adapters that convert messages at the edge and call the packages.

``set_initial_estimate`` (estimate), ``collect_data`` (collect + dataset), ``simulator`` and
``demo_runner`` (demo), each started by the script of the same name; ``node_main`` and
``ros_conversions`` are what they share. No node imports another node.
"""
