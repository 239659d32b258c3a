# OpenCV's sample stereo photographs as two cameras (the real-data rostest stereo_photos.test).
version: 3
description_file: "stereo.urdf"
world_link: "world"
anchored_sensor: "left_camera"
max_duration_between_msgs: 0.1
sensors:
  left_camera:
    link: "left_camera"
    parent_link: "world"
    child_link: "left_camera"
    topic_name: "/left/image_raw"
    modality: "rgb"
  right_camera:
    link: "right_camera"
    parent_link: "world"
    child_link: "right_camera"
    topic_name: "/right/image_raw"
    modality: "rgb"
calibration_patterns:
  pattern_1:
    link: "pattern_link"
    parent_link: "world"
    fixed: false
    pattern_type: "chessboard"
    border_size: 0.025
    dimension: {x: 9, y: 6}
    size: 0.025
