<?xml version="1.0"?>
<package format="2">
  <name>atom_rviz_calibration</name>
  <version>0.1.0</version>
  <description>Calibrate every sensor of a multi-sensor, multi-modal robot from one RViz panel:
    configuration, initial estimate, data collection and ATOM-style joint optimisation.</description>
  <maintainer email="dev@atom-rviz-calibration.invalid">atom_rviz_calibration developers</maintainer>
  <license>GPLv3</license>

  <buildtool_depend>catkin</buildtool_depend>

  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>

  <depend>roscpp</depend>
  <depend>rospy</depend>
  <depend>rviz</depend>
  <depend>pluginlib</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>interactive_markers</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_msgs</depend>

  <exec_depend>robot_state_publisher</exec_depend>
  <exec_depend>rosbag</exec_depend>

  <test_depend>rostest</test_depend>

  <export>
    <rviz plugin="${prefix}/plugin_description.xml"/>
  </export>
</package>
