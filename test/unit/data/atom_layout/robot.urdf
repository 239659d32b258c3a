<?xml version="1.0"?>
<!-- synthetic test robot -->
<robot name="synthetic">
  <link name="base_link"/>
  <link name="ee_link"/>
  <link name="hand_camera_link"/>
  <link name="hand_camera_optical"/>
  <link name="tripod_top"/>
  <link name="world"/>
  <link name="world_camera_link"/>
  <link name="world_camera_optical"/>
  <joint name="world_to_base" type="fixed">
    <parent link="world"/>
    <child link="base_link"/>
    <origin xyz="0 0 0" rpy="0 -0 0"/>
  </joint>
  <joint name="base_to_tripod" type="fixed">
    <parent link="base_link"/>
    <child link="tripod_top"/>
    <origin xyz="0 0 1.2" rpy="0 -0 0"/>
  </joint>
  <joint name="base_to_ee" type="floating">
    <parent link="base_link"/>
    <child link="ee_link"/>
    <origin xyz="0 0 0" rpy="0 -0 0"/>
  </joint>
  <joint name="world_camera_link_joint" type="fixed">
    <parent link="tripod_top"/>
    <child link="world_camera_link"/>
    <origin xyz="0 0 0.1" rpy="0 -0 0"/>
  </joint>
  <joint name="world_camera_optical_joint" type="fixed">
    <parent link="world_camera_link"/>
    <child link="world_camera_optical"/>
    <origin xyz="0 0 0" rpy="-1.57079633 0 -1.57079633"/>
  </joint>
  <joint name="hand_camera_link_joint" type="fixed">
    <parent link="ee_link"/>
    <child link="hand_camera_link"/>
    <origin xyz="0 0 0.05" rpy="0 -0 0"/>
  </joint>
  <joint name="hand_camera_optical_joint" type="fixed">
    <parent link="hand_camera_link"/>
    <child link="hand_camera_optical"/>
    <origin xyz="0 0 0" rpy="-1.57079633 0 -1.57079633"/>
  </joint>
</robot>
