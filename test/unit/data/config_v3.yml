# ATOM version-3 calibration config for the unit tests (every modality, two patterns).

# Relative paths are relative to this file's folder.
description_file: "robot.urdf"
bag_file: "${ATOM_TEST_BAGS}/demo.bag"
world_link: "world"

sensors:
  # The arm's camera.
  hand_camera:
    link: "hand_camera_rgb_optical_frame"
    parent_link: "ee_link"
    child_link: "hand_camera_link"
    topic_name: "/hand_camera/image_raw"
    modality: "rgb"
    throttle: 5
  world_depth:
    link: "world_camera_depth_optical_frame"
    parent_link: "tripod_right_support"
    child_link: "world_camera_link"
    topic_name: "/world_camera/depth/image_raw"
    modality: "depth"
    throttle:
  lidar3d:
    link: "3dlidar"
    parent_link: "tripod_left_support"
    child_link: "3dlidar_base_link"
    topic_name: "/lidar3d/points"
    modality: "lidar3d"
  lidar2d:
    link: "2dlidar"
    parent_link: "base_link"
    child_link: "2dlidar_base_link"
    topic_name: "/lidar2d/scan"
    modality: "lidar2d"

additional_tfs:
  base:
    parent_link: "world"
    child_link: "base_link"

joints:
  shoulder_pan_joint:
    params_to_calibrate: ["position_bias"]

calibration_patterns:
  pattern_1:
    link: "pattern_link"
    parent_link: "world"
    fixed: false
    pattern_type: "charuco"
    dictionary: "DICT_5X5_100"
    mesh_file: "package://atom_calibration/meshes/charuco_5X5_800x600.dae"
    border_size: { "x": 0.10, "y": 0.09 }  # metres
    dimension: { "x": 11, "y": 8 }          # inner corners
    size: 0.06
    inner_size: 0.045
  board_2:
    link: "board_2_link"
    parent_link: "world"
    fixed: true
    pattern_type: "chessboard"
    border_size: 0.02
    dimension: { "x": 9, "y": 6 }
    size: 0.1

anchored_sensor: "hand_camera"

# Seconds, in version 3.
max_duration_between_msgs: 0.1
package_name: "mmtbot_calibration"
version: 3
