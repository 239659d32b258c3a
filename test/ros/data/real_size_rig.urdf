<?xml version="1.0"?>
<robot name="real_size_rig">
  <link name="world"/>
  <link name="base_link"/>
  <joint name="world_to_base" type="fixed"><parent link="world"/><child link="base_link"/><origin xyz="0 0 1" rpy="0 0 0"/></joint>
  <link name="cam_hd_link"/>
  <joint name="cam_hd_joint" type="fixed"><parent link="base_link"/><child link="cam_hd_link"/><origin xyz="0 0 0" rpy="0 0 0"/></joint>
  <link name="cam_hd_optical"/>
  <joint name="cam_hd_optical_joint" type="fixed"><parent link="cam_hd_link"/><child link="cam_hd_optical"/><origin xyz="0 0 0" rpy="-1.5707963 0 -1.5707963"/></joint>
  <link name="cam_4k_link"/>
  <joint name="cam_4k_joint" type="fixed"><parent link="base_link"/><child link="cam_4k_link"/><origin xyz="0 0 0" rpy="0 0 0"/></joint>
  <link name="cam_4k_optical"/>
  <joint name="cam_4k_optical_joint" type="fixed"><parent link="cam_4k_link"/><child link="cam_4k_optical"/><origin xyz="0 0 0" rpy="-1.5707963 0 -1.5707963"/></joint>
  <link name="lidar_link"/>
  <joint name="lidar_joint" type="fixed"><parent link="base_link"/><child link="lidar_link"/><origin xyz="0 0 0" rpy="0 0 0"/></joint>
  <link name="depth_link"/>
  <joint name="depth_joint" type="fixed"><parent link="base_link"/><child link="depth_link"/><origin xyz="0 0 0" rpy="0 0 0"/></joint>
  <link name="depth_optical"/>
  <joint name="depth_optical_joint" type="fixed"><parent link="depth_link"/><child link="depth_optical"/><origin xyz="0 0 0" rpy="-1.5707963 0 -1.5707963"/></joint>
</robot>
