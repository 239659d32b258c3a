<?xml version="1.0"?>
<package format="2">
  <name>mmtbot_calibration</name>
  <version>0.0.1</version>
  <description>Test fixture: a calibration package holding an ATOM version-2 config.</description>
  <maintainer email="test@example.com">test</maintainer>
  <license>BSD</license>
  <buildtool_depend>catkin</buildtool_depend>
</package>
