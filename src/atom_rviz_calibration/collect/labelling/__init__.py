"""Labelling of sensor data (pure Python): camera corners, 3D LiDAR board points, 2D scan segments,
depth-image board pixels.

The collect_data node and the demo dataset maker call these exact functions. Data that does not
show the pattern gives ``detected: False``; input of the wrong kind (an image of the wrong shape,
an unknown pattern type or ArUco dictionary) raises :class:`~atom_rviz_calibration.errors.LabellingError`.
"""
from ...errors import LabellingError
from .camera import MIN_CHARUCO_CORNERS, aruco_dictionary, charuco_board, detect_corners
from .lidar2d import label_scan, scan_points
from .depth import label_depth
from .lidar3d import label_cloud, rings_from_elevation

__all__ = ["LabellingError", "MIN_CHARUCO_CORNERS", "aruco_dictionary", "charuco_board", "detect_corners",
           "label_scan", "scan_points", "label_cloud", "rings_from_elevation",
           "label_depth"]
