#
#   ATOM FRAMEWORK
#   https://github.com/lardemua/atom
#
# This yaml file describes your calibration!

# You can start by defining your robotic system.
# This is the URDF file (or xacro) that describes your robot.
# Every time a path to a file is requested you can use
#
#   - Absolute Path
#       Example 1: /home/user/ros_workspace/your_package/urdf/description.urdf.xacro
#       Example 2: file://home/user/ros_workspace/your_package/urdf/description.urdf.xacro
#
#   - Path Expansion
#       Example 1: ${HOME}/user/${YOUR_VARIABLE}/your_package/urdf/description.urdf.xacro
#       Example 2: ~/user/ros_workspace/your_package/urdf/description.urdf.xacro
#
#       NOTE: It is up to you to guarantee the environment variable exists.
#
#   - ROS Package Reference
#       Example: package://your_package/urdf/description.urdf.xacro
#
description_file: "package://mmtbot_description/urdf/larcc.urdf.xacro"

# The calibration framework requires a bagfile to extract the necessary data for the calibration.
bag_file: "$ROS_BAGS/mmtbot/11_03_2021.bag"

# You must define a frame of reference for the optimization process.
# It must exist in the transformation chains of all the sensors which are being calibrated.
world_link: "world"

# ATOM will calibrate the extrinsic parameters of your sensors.
# In this section you should discriminate the sensors that will be part of the calibrations.
sensors:
  # Each key will define a sensor and its name, which will be use throughout the calibration.
  # Each sensor definition must have the following properties:
  #       link:
  #           The frame of the sensor's data (i.e. the header.frame_id).
  #       parent_link:
  #           The parent link of the transformation (i.e. link) to be calibrated.
  #       child_link:
  #           This is the transformation (i.e. link) that we be optimized.
  #       topic_name:
  #           Name of the ROS topic that contains the data produced by this sensor.
  #           If you are calibrating an camera, you should use the raw image produced by the
  #           sensors. Aditionally, it the topic is an image it will automatically use the
  #           respective 'camera_info' topic.
  #
  # Example:
  hand_camera:
    link: "hand_camera_rgb_optical_frame"
    parent_link: "ee_link"
    child_link: "hand_camera_link"
    topic_name: "/hand_camera/rgb/image_raw"

  world_camera:
    link: "world_camera_rgb_optical_frame"
    parent_link: "tripod_right_support"
    child_link: "world_camera_link"
    topic_name: "/world_camera/rgb/image_raw"

  3dlidar:
    link: "3dlidar"
    parent_link: "tripod_left_support"
    child_link: "3dlidar_base_link"
    topic_name: "/3dlidar/points"

# The calibration requires a detectable pattern.
# This section describes the properties of the calibration pattern used in the calibration.
calibration_pattern:
  # The frame id (or link) of the pattern.
  # This link/transformation will be optimized.
  link: "pattern_link"

  # The parent frame id (or link) of the pattern.
  # For example, in hand-eye calibration the parent link
  # of the pattern can be the end-effector or the base of the arm
  parent_link: "world"

  # Defines if the pattern link is the same in all collections (i.e. fixed=true).
  # or each collection will have its own estimative of the link transformation.
  fixed: false

  # The type of pattern used for the calibration.
  # Supported pattern are:
  # - chessboard
  # - charuco
  pattern_type: "charuco"

  # If the pattern type is "charuco" you need to define
  # the aruco dictionary used by the pattern.
  # See https://docs.opencv.org/trunk/dc/df7/dictionary_8hpp.html
  # dictionary: "DICT_5X5"
  dictionary: "DICT_5X5_100"

  # Mesh file (collada.dae or stl) for showing pattern on rviz. URI or regular path.
  # See: description_file
  # mesh_file: "package://atom_calibration/meshes/charuco_5x5.dae"
  mesh_file: "package://mmtbot_gazebo/models/charuco_800x600/charuco_800x600.dae"

  # The border width from the edge corner to the pattern physical edge.
  # Used for 3D sensors and lidars.
  # It can be a scalar (same border in x and y directions), or it can be {'x': ..., 'y': ,,,}
  border_size: { 'x': 0.10, 'y': 0.09 }

  # The number of corners the pattern has in the X and Y dimensions.
  # Note: The charuco detector uses the number of squares per dimension in its detector.
  # Internally we add a +1 to Y and X dimensions to account for that.
  # Therfore, the number of corners should be used even for the charuco pattern
  dimension: { "x": 11, "y": 8 }

  # The length of the square edge.
  size: 0.06

  # The length of the charuco inner marker.
  inner_size: 0.045

# Miscellaneous configuration

# If your calibration problem is not fully constrained you should anchored one of the sensors.
# This makes it immovable during the optimization.
# This is typically referred to as gauge freedom.
anchored_sensor: ""

# Max time delta (in milliseconds) between sensor data messages when creating a collection.
max_duration_between_msgs: 1000
