# ATOM calibration configuration (schema version 3) of the bundled demo robot.
# The simulator (rosrun atom_rviz_calibration simulator) and the dataset maker
# (rosrun atom_rviz_calibration make_demo_dataset) produce data that matches this file.

# Robot description the user believes in (the *nominal* one). package:// is resolved with rospack.
description_file: "package://atom_rviz_calibration/demo/urdf/demo_robot.urdf"

# Bag with the sensor stream (optional; scripts/write_demo_bag writes one). Empty: live topics.
bag_file: ""

# Root of the TF tree every transform is expressed in.
world_link: "world"

# One entry per sensor.
#   link        : frame of the sensor's data (the message's header.frame_id)
#   parent_link : parent of the sensor's atomic (uncertain) joint
#   child_link  : child of that joint; the optimiser estimates parent_link -> child_link
#   topic_name  : the data topic (Image, PointCloud2 or LaserScan)
#   modality    : rgb | lidar3d | lidar2d | depth
#   throttle    : maximum rate (Hz) at which collect_data looks at the topic
sensors:
  hand_camera:
    link: "hand_camera_optical_frame"
    parent_link: "ee_link"
    child_link: "hand_camera_link"
    topic_name: "/hand_camera/image_raw"
    modality: "rgb"
    throttle: 5
  world_camera:
    link: "world_camera_optical_frame"
    parent_link: "tripod_top"
    child_link: "world_camera_link"
    topic_name: "/world_camera/image_raw"
    modality: "rgb"
    throttle: 5
  lidar3d:
    link: "lidar3d"
    parent_link: "tripod_top"
    child_link: "lidar3d_base_link"
    topic_name: "/lidar3d/points"
    modality: "lidar3d"
    throttle: 5
  lidar2d:
    link: "lidar2d_link"
    parent_link: "base_link"
    child_link: "lidar2d_link"
    topic_name: "/lidar2d/scan"
    modality: "lidar2d"
    throttle: 5
  # the RGB-D camera: its colour and depth images are two sensors, each with its own mount
  rgbd_rgb:
    link: "rgbd_rgb_optical_frame"
    parent_link: "rgbd_link"
    child_link: "rgbd_rgb_link"
    topic_name: "/rgbd/rgb/image_raw"
    modality: "rgb"
    throttle: 5
  rgbd_depth:
    link: "rgbd_depth_optical_frame"
    parent_link: "rgbd_link"
    child_link: "rgbd_depth_link"
    topic_name: "/rgbd/depth/image_raw"
    modality: "depth"
    throttle: 5

# Extra transforms to calibrate too, each a parent -> child transform of the description (none for
# the demo; make_demo_dataset --scenario held calibrates the mount of a board held by the arm).
additional_tfs: {}

# Joints whose parameters are calibrated too: any of origin_x origin_y origin_z origin_roll
# origin_pitch origin_yaw (m, rad) and position_bias (what the joint really is minus what its
# encoder says). The demo arm's true lift and elbow joints are off their encoders, and its
# wrist joint sits a few millimetres away from where the description puts it.
joints:
  shoulder_lift_joint:
    params_to_calibrate: ["position_bias"]
  elbow_joint:
    params_to_calibrate: ["position_bias"]
  wrist_joint:
    params_to_calibrate: ["origin_x", "origin_z"]

# The calibration board(s).
#   link          : the pattern's frame (origin at the first inner corner, see patterns.py)
#   parent_link   : frame the pattern pose is estimated in
#   fixed         : false -> the board moves between collections (one pose per collection)
#   pattern_type  : charuco | chessboard
#   dictionary    : ArUco dictionary of the ChArUco markers (OpenCV name)
#   mesh_file     : mesh shown in RViz (optional; empty: drawn from the geometry below)
#   border_size   : board edge beyond the outer inner corners, metres (>= size for ChArUco)
#   dimension     : number of inner corners along x and y
#   size          : square side, metres
#   inner_size    : ChArUco marker side, metres
calibration_patterns:
  pattern_1:
    link: "pattern_link"
    parent_link: "world"
    fixed: false
    pattern_type: "charuco"
    dictionary: "DICT_4X4_100"
    mesh_file: ""
    border_size: {x: 0.08, y: 0.08}
    dimension: {x: 11, y: 8}
    size: 0.06
    inner_size: 0.045

# Sensor whose atomic transform is held fixed (the gauge). Empty: none; the moving hand camera
# (seen from many arm poses) already makes the problem fully constrained.
anchored_sensor: ""

# Seconds: the messages of one collection must all lie within this interval of each other.
max_duration_between_msgs: 0.5

package_name: "atom_rviz_calibration"
version: 3.0
