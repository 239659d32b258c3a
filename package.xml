<?xml version="1.0"?>
<package format="3">
  <name>atom_rviz_calibration</name>
  <version>0.1.0</version>
  <description>Calibrate every sensor of a multi-sensor, multi-modal robot from one RViz panel:
    configuration, initial estimate, data collection and ATOM-style joint optimisation.</description>
  <maintainer email="dev@atom-rviz-calibration.invalid">atom_rviz_calibration developers</maintainer>
  <license>GPLv3</license>

  <!-- Every dependency by its rosdep key, so rosdep installs them (see the README: "Use it in
       your own workspace"); test/unit/test_dependencies.py fails when the code imports or links
       something that is not listed here. -->
  <buildtool_depend>catkin</buildtool_depend>
  <buildtool_depend condition="$ROS_PYTHON_VERSION == 3">python3-setuptools</buildtool_depend>

  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>

  <!-- ROS packages: the nodes (rospy), the panel (roscpp, rviz, pluginlib), messages and services -->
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
  <exec_depend>rosgraph</exec_depend>             <!-- calibrate: is a master up -->
  <exec_depend>roslaunch</exec_depend>            <!-- launch/*.launch; the panel starts the back ends -->
  <exec_depend>rosbash</exec_depend>              <!-- rosrun: the panel runs calibrate / config_tool -->
  <exec_depend>rosbag</exec_depend>               <!-- bags: write_demo_bag, collect_data from a bag -->
  <exec_depend>robot_state_publisher</exec_depend> <!-- launch files publish the robot's TF -->
  <exec_depend>xacro</exec_depend>                <!-- xacro robot descriptions -->

  <!-- The panel: Qt 5 Widgets / Concurrent / Charts -->
  <build_depend>qtbase5-dev</build_depend>
  <depend>libqt5-charts-dev</depend>
  <exec_depend>libqt5-widgets</exec_depend>
  <exec_depend>libqt5-concurrent</exec_depend>

  <!-- The pure-Python core -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-opencv</exec_depend>
  <exec_depend>python3-ruamel.yaml</exec_depend>
  <exec_depend>python3-rospkg</exec_depend>       <!-- package:// paths in config.yml -->

  <!-- Tests: pytest (test/unit), rostest (test/ros), gtest (test/panel) -->
  <test_depend>rostest</test_depend>
  <test_depend>rosunit</test_depend>
  <test_depend>rosservice</test_depend>
  <test_depend>rosgraph_msgs</test_depend>
  <test_depend>genmsg</test_depend>
  <test_depend>tf2</test_depend>             <!-- the panel logic test's pose maths -->
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-pytest-timeout</test_depend>

  <export>
    <rviz plugin="${prefix}/plugin_description.xml"/>
  </export>
</package>
