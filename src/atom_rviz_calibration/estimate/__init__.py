"""The initial estimate: every calibrated sensor's atomic transform placed by hand, validated,
reset, and saved into a copy of the robot description. Pure Python; the set_initial_estimate node
adapts it to ROS (interactive markers, services, TF)."""
from ..errors import InitialEstimateError
from .poses import (MAX_TRANSLATION, QUAT_NORM_TOLERANCE, AtomicJoint, SensorPoses, default_output_path,
                    floating_description, pose_from_msg_values, save_initial_estimate)

__all__ = ["InitialEstimateError", "MAX_TRANSLATION", "QUAT_NORM_TOLERANCE", "AtomicJoint", "SensorPoses",
           "default_output_path", "floating_description", "pose_from_msg_values", "save_initial_estimate"]
