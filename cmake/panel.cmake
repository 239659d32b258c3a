# The "ATOM Calibration" RViz panel plugin.
find_package(Qt5 REQUIRED COMPONENTS Widgets Concurrent Charts)
set(CMAKE_AUTOMOC ON)
set(CMAKE_AUTOUIC ON)
set(CMAKE_AUTOUIC_SEARCH_PATHS ${CMAKE_CURRENT_SOURCE_DIR}/ui)
add_definitions(-DQT_NO_KEYWORDS)

include_directories(include ${catkin_INCLUDE_DIRS})

set(ATOM_PANEL_HEADERS
  include/atom_rviz_calibration/calibration_panel.h)
set(ATOM_PANEL_SOURCES
  src/panel/calibration_panel.cpp)
set(ATOM_PANEL_UIS
  ui/calibration_panel.ui)

add_library(atom_rviz_calibration_panel ${ATOM_PANEL_SOURCES} ${ATOM_PANEL_HEADERS} ${ATOM_PANEL_UIS})
target_link_libraries(atom_rviz_calibration_panel ${catkin_LIBRARIES} Qt5::Widgets Qt5::Concurrent Qt5::Charts)
add_dependencies(atom_rviz_calibration_panel ${PROJECT_NAME}_generate_messages_cpp ${catkin_EXPORTED_TARGETS})

install(TARGETS atom_rviz_calibration_panel
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
