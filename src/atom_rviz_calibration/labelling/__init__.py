"""Labelling of sensor data (pure Python): camera corners, 3D LiDAR board points, 2D scan segments.

The collect_data node and the demo dataset maker call these exact functions.
"""
