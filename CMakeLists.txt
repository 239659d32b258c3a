cmake_minimum_required(VERSION 3.10)
project(atom_rviz_calibration)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(catkin REQUIRED COMPONENTS
  roscpp rospy rviz pluginlib std_msgs geometry_msgs sensor_msgs visualization_msgs
  interactive_markers tf2_ros std_srvs message_generation)

catkin_python_setup()

add_service_files(FILES
  GetSensorInteractiveMarker.srv
  SetSensorInteractiveMarker.srv
  SaveCollection.srv
  DeleteCollection.srv
  GetDataset.srv
  ShowCollection.srv
  GetSummary.srv)
add_message_files(FILES OptimizationProgress.msg CollectReadiness.msg SensorPoses.msg Coverage.msg)
generate_messages(DEPENDENCIES std_msgs geometry_msgs)

catkin_package(CATKIN_DEPENDS message_runtime rospy roscpp std_msgs std_srvs visualization_msgs)

# The RViz panel (C++ / Qt): its own file, so panel work does not touch this one.
include(cmake/panel.cmake)

# Thin Python executables: every file in scripts/ is a node or a command.
file(GLOB ATOM_SCRIPTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scripts/*)
catkin_install_python(PROGRAMS ${ATOM_SCRIPTS}
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# Everything the launch files, the panel and the demo read at run time. The demo's
# calibration/config.yml is a link to calibration/config.yml in the source tree: the install space
# gets the file itself, so it holds no link.
install(FILES plugin_description.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(DIRECTORY launch rviz calibration DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(DIRECTORY demo DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}
  REGEX "demo/calibration/config\\.yml$" EXCLUDE)
install(FILES calibration/config.yml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}/demo/calibration)

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  # Every integration test is a .test launch file under test/ros/.
  file(GLOB ATOM_ROSTESTS CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/test/ros/*.test)
  foreach(t ${ATOM_ROSTESTS})
    add_rostest(${t})
  endforeach()
  include(cmake/panel_tests.cmake OPTIONAL)
endif()
