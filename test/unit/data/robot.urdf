<?xml version="1.0"?>
<!-- Minimal test robot for config validation: links and joints only (no geometry). -->
<robot name="mmtbot_test">
  <link name="world"/>
  <link name="base_link"/>
  <link name="ee_link"/>
  <link name="hand_camera_link"/>
  <link name="hand_camera_rgb_optical_frame"/>
  <link name="tripod_left_support"/>
  <link name="tripod_right_support"/>
  <link name="world_camera_link"/>
  <link name="world_camera_rgb_optical_frame"/>
  <link name="world_camera_depth_optical_frame"/>
  <link name="3dlidar_base_link"/>
  <link name="3dlidar"/>
  <link name="2dlidar_base_link"/>
  <link name="2dlidar"/>
  <joint name="world_to_base" type="fixed"><parent link="world"/><child link="base_link"/></joint>
  <joint name="shoulder_pan_joint" type="revolute"><parent link="base_link"/><child link="ee_link"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="ee_to_hand_camera" type="fixed"><parent link="ee_link"/><child link="hand_camera_link"/></joint>
  <joint name="hand_camera_optical" type="fixed"><parent link="hand_camera_link"/><child link="hand_camera_rgb_optical_frame"/></joint>
  <joint name="world_to_left" type="fixed"><parent link="world"/><child link="tripod_left_support"/></joint>
  <joint name="world_to_right" type="fixed"><parent link="world"/><child link="tripod_right_support"/></joint>
  <joint name="right_to_world_camera" type="fixed"><parent link="tripod_right_support"/><child link="world_camera_link"/></joint>
  <joint name="world_camera_optical" type="fixed"><parent link="world_camera_link"/><child link="world_camera_rgb_optical_frame"/></joint>
  <joint name="world_camera_depth" type="fixed"><parent link="world_camera_link"/><child link="world_camera_depth_optical_frame"/></joint>
  <joint name="left_to_3dlidar" type="fixed"><parent link="tripod_left_support"/><child link="3dlidar_base_link"/></joint>
  <joint name="3dlidar_joint" type="fixed"><parent link="3dlidar_base_link"/><child link="3dlidar"/></joint>
  <joint name="base_to_2dlidar" type="fixed"><parent link="base_link"/><child link="2dlidar_base_link"/></joint>
  <joint name="2dlidar_joint" type="fixed"><parent link="2dlidar_base_link"/><child link="2dlidar"/></joint>
</robot>
