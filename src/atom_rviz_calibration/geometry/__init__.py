"""Geometry: rigid transforms (4x4, metres / radians), URDF robot descriptions, calibration
patterns, and loading a config's robot description. Pure Python; never imports rospy."""
from .description import load_description
from .patterns import Pattern
from .transforms import (concat, invert, matrix_from_quat, matrix_from_rotvec, matrix_from_rotvec_trans,
                         matrix_from_rpy, matrix_from_trans_quat, matrix_from_xyz_rpy, perturb, quat_from_matrix,
                         quat_from_rotvec, quat_from_rpy, rotation_angle, rotvec_from_matrix, rotvec_from_quat,
                         rotvec_trans_from_matrix, rpy_from_matrix, skew, trans_quat_from_matrix, transform,
                         transform_error, transform_points, xyz_rpy_from_matrix)
from .urdf import MOVING_TYPES, Joint, Robot, expand_xacro, update_joint_origins_text

__all__ = ["load_description", "Pattern", "Robot", "Joint", "MOVING_TYPES", "expand_xacro",
           "update_joint_origins_text", "concat", "invert", "matrix_from_quat", "matrix_from_rotvec",
           "matrix_from_rotvec_trans", "matrix_from_rpy", "matrix_from_trans_quat", "matrix_from_xyz_rpy",
           "perturb", "quat_from_matrix", "quat_from_rotvec", "quat_from_rpy", "rotation_angle",
           "rotvec_from_matrix", "rotvec_from_quat", "rotvec_trans_from_matrix", "rpy_from_matrix", "skew",
           "trans_quat_from_matrix", "transform", "transform_error", "transform_points", "xyz_rpy_from_matrix"]
