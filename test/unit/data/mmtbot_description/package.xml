<?xml version="1.0"?>
<package format="2">
  <name>mmtbot_description</name>
  <version>0.0.1</version>
  <description>Test fixture: a robot description package (for package:// resolution).</description>
  <maintainer email="test@example.com">test</maintainer>
  <license>BSD</license>
  <buildtool_depend>catkin</buildtool_depend>
</package>
