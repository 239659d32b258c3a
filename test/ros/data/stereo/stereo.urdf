<?xml version="1.0"?>
<!-- Two cameras side by side (OpenCV's sample stereo photographs): the frames are the cameras'
     optical frames (z forward, x right, y down); the left one is the world. -->
<robot name="stereo">
  <link name="world"/>
  <link name="left_camera"/>
  <link name="right_camera"/>
  <joint name="left_camera_joint" type="fixed">
    <parent link="world"/>
    <child link="left_camera"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="right_camera_joint" type="fixed">
    <parent link="world"/>
    <child link="right_camera"/>
    <origin xyz="0.08 0 0" rpy="0 0 0"/>
  </joint>
</robot>
