"""Data collection: the collector core (latest labelled message per sensor, synchronised,
atomic saves) and the labelling functions. Pure Python; the collect_data node adapts it to ROS."""
from ..errors import CollectError
from .collector import (DEFAULT_SEED, Collector, Labelled, Observation, StillDetector, check_sync,
                        lidar_points, signature, summary_item)
from .labelling import LabellingError, detect_corners, label_cloud, label_scan

__all__ = ["CollectError", "DEFAULT_SEED", "Collector", "Labelled", "Observation", "StillDetector",
           "check_sync", "lidar_points", "signature", "summary_item", "LabellingError", "detect_corners",
           "label_cloud", "label_scan"]
