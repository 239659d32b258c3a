# The "ATOM Calibration" RViz panel plugin (one shell + one class per tab, .ui files in ui/).
find_package(Qt5 REQUIRED COMPONENTS Widgets Concurrent Charts)
set(CMAKE_AUTOMOC ON)
set(CMAKE_AUTOUIC ON)
set(CMAKE_AUTOUIC_SEARCH_PATHS ${CMAKE_CURRENT_SOURCE_DIR}/ui)
add_definitions(-DQT_NO_KEYWORDS)

include_directories(include ${catkin_INCLUDE_DIRS})

set(ATOM_PANEL_HEADERS
  include/atom_rviz_calibration/backend_link.h
  include/atom_rviz_calibration/calibrate_command.h
  include/atom_rviz_calibration/calibration_panel.h
  include/atom_rviz_calibration/calibration_tab.h
  include/atom_rviz_calibration/collect_data_tab.h
  include/atom_rviz_calibration/config_tool_client.h
  include/atom_rviz_calibration/configuration_tab.h
  include/atom_rviz_calibration/initial_estimate_tab.h
  include/atom_rviz_calibration/panel_types.h
  include/atom_rviz_calibration/pose_math.h
  include/atom_rviz_calibration/progress_charts.h)
set(ATOM_PANEL_SOURCES
  src/panel/backend_link.cpp
  src/panel/calibrate_command.cpp
  src/panel/calibration_panel.cpp
  src/panel/calibration_tab.cpp
  src/panel/collect_data_tab.cpp
  src/panel/config_tool_client.cpp
  src/panel/configuration_tab.cpp
  src/panel/dataset_summary.cpp
  src/panel/initial_estimate_tab.cpp
  src/panel/pose_math.cpp
  src/panel/progress_charts.cpp)
set(ATOM_PANEL_UIS
  ui/calibration_panel.ui
  ui/calibration_tab.ui
  ui/collect_data_tab.ui
  ui/configuration_tab.ui
  ui/initial_estimate_tab.ui)

add_library(atom_rviz_calibration_panel ${ATOM_PANEL_SOURCES} ${ATOM_PANEL_HEADERS} ${ATOM_PANEL_UIS})
target_compile_options(atom_rviz_calibration_panel PRIVATE -Wall -Wextra)
target_link_libraries(atom_rviz_calibration_panel ${catkin_LIBRARIES} Qt5::Widgets Qt5::Concurrent Qt5::Charts)
add_dependencies(atom_rviz_calibration_panel ${PROJECT_NAME}_generate_messages_cpp ${catkin_EXPORTED_TARGETS})

install(TARGETS atom_rviz_calibration_panel
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
