<?xml version="1.0"?>
<!-- Minimal xacro for config validation tests: a macro generates a camera's two links. -->
<robot name="larcc_test" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:macro name="camera" params="name parent">
    <link name="${name}_link"/>
    <link name="${name}_rgb_optical_frame"/>
    <joint name="${parent}_to_${name}" type="fixed"><parent link="${parent}"/><child link="${name}_link"/></joint>
    <joint name="${name}_optical" type="fixed"><parent link="${name}_link"/><child link="${name}_rgb_optical_frame"/></joint>
  </xacro:macro>
  <link name="world"/>
  <link name="ee_link"/>
  <link name="tripod_left_support"/>
  <link name="tripod_right_support"/>
  <link name="3dlidar_base_link"/>
  <link name="3dlidar"/>
  <joint name="world_to_ee" type="fixed"><parent link="world"/><child link="ee_link"/></joint>
  <joint name="world_to_left" type="fixed"><parent link="world"/><child link="tripod_left_support"/></joint>
  <joint name="world_to_right" type="fixed"><parent link="world"/><child link="tripod_right_support"/></joint>
  <joint name="left_to_3dlidar" type="fixed"><parent link="tripod_left_support"/><child link="3dlidar_base_link"/></joint>
  <joint name="3dlidar_joint" type="fixed"><parent link="3dlidar_base_link"/><child link="3dlidar"/></joint>
  <xacro:camera name="hand_camera" parent="ee_link"/>
  <xacro:camera name="world_camera" parent="tripod_right_support"/>
</robot>
