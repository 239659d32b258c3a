# collect_data config of the real-size stream (test/ros/real_size_stream.py): a 1920x1080 camera,
# a 128-ring LiDAR and a 1280x720 depth camera (the short soak rostest).
description_file: package://atom_rviz_calibration/test/ros/data/real_size_rig.urdf
bag_file: ''
world_link: world
additional_tfs: {}
joints: {}
anchored_sensor: ''
max_duration_between_msgs: 0.5
package_name: atom_rviz_calibration
version: 3.0
calibration_patterns:
  pattern_1:
    link: pattern_link
    parent_link: world
    fixed: false
    pattern_type: charuco
    dictionary: DICT_4X4_100
    mesh_file: null
    border_size:
      x: 0.08
      y: 0.08
    dimension:
      x: 11
      y: 8
    size: 0.06
    inner_size: 0.045
sensors:
  cam_hd:
    link: cam_hd_optical
    parent_link: base_link
    child_link: cam_hd_link
    topic_name: /cam_hd/image_raw
    modality: rgb
  lidar:
    link: lidar_link
    parent_link: base_link
    child_link: lidar_link
    topic_name: /lidar/points
    modality: lidar3d
  depth:
    link: depth_optical
    parent_link: base_link
    child_link: depth_link
    topic_name: /depth/image_raw
    modality: depth
