"""The ATOM dataset (dataset.json + side files; layout: docs/dataset.md): load / save, structure
checks, side files (images, PCD), the sensor entry, the incremental store the collect_data node
writes through, and the safe collection / sensor selections. Pure Python; never imports rospy."""
from .check import check_collection, check_dataset
from .entries import sensor_entry
from .file import (DATASET_FILE, DATASET_VERSION, collection_key, dataset_file, dataset_folder, dumps,
                   load_dataset, load_sensor_data, save_dataset)
from .files import ATOM_DEPTH_SCALE, check_side_file_name, depth_metres, depth_png, read_image, read_pcd, write_image, write_pcd
from .selection import compile_lambda, describe_keys, select_collections, select_sensors
from .store import DatasetStore

__all__ = ["ATOM_DEPTH_SCALE", "depth_metres", "depth_png", "check_collection", "check_dataset", "sensor_entry", "DATASET_FILE", "DATASET_VERSION",
           "collection_key", "dataset_file", "dataset_folder", "dumps", "load_dataset", "load_sensor_data",
           "save_dataset", "check_side_file_name", "read_image", "read_pcd", "write_image", "write_pcd",
           "compile_lambda", "describe_keys", "select_collections", "select_sensors", "DatasetStore"]
