"""The calibration config.yml (ATOM version 3, and version 2): its schema and the one list of each
kind of value it takes, file references, validation, round-trip load / edit / save. Pure Python."""
from .file import CalibrationConfig, apply_changes, dump_yaml, find_package_config, load_config, save_config
from .limits import MAX_DEPTH, shape_problem
from .paths import find_package, resolve_path
from .crosscheck import check, urdf_names, validate
from .schema import (ARUCO_DICTIONARIES, IMAGE_MODALITIES, LIDAR_MODALITIES, MODALITIES, MSG_TYPES, PATTERN_TYPES,
                     V2_PATTERN_NAME, infer_modality, normalise, plain, schema_lists)

__all__ = ["MAX_DEPTH", "shape_problem", "CalibrationConfig", "apply_changes", "dump_yaml", "find_package_config",
           "load_config", "save_config", "find_package", "resolve_path", "ARUCO_DICTIONARIES", "IMAGE_MODALITIES",
           "LIDAR_MODALITIES", "MODALITIES", "MSG_TYPES", "PATTERN_TYPES", "V2_PATTERN_NAME", "infer_modality",
           "normalise", "plain", "schema_lists", "check", "urdf_names", "validate"]
