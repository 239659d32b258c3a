# The "ATOM Calibration" RViz panel plugin: the shell, the code the tabs share (common/) and one
# folder per tab (tabs/<tab>/); .ui files in ui/.
find_package(Qt5 REQUIRED COMPONENTS Widgets Concurrent Charts)
set(CMAKE_AUTOMOC ON)
set(CMAKE_AUTOUIC ON)
set(CMAKE_AUTOUIC_SEARCH_PATHS ${CMAKE_CURRENT_SOURCE_DIR}/ui)
add_definitions(-DQT_NO_KEYWORDS)

include_directories(include ${catkin_INCLUDE_DIRS})

file(GLOB_RECURSE ATOM_PANEL_HEADERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/include/atom_rviz_calibration/*.h)
file(GLOB_RECURSE ATOM_PANEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/panel/*.cpp)
file(GLOB ATOM_PANEL_UIS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ui/*.ui)

add_library(atom_rviz_calibration_panel ${ATOM_PANEL_SOURCES} ${ATOM_PANEL_HEADERS} ${ATOM_PANEL_UIS})
target_compile_options(atom_rviz_calibration_panel PRIVATE -Wall -Wextra)
target_link_libraries(atom_rviz_calibration_panel ${catkin_LIBRARIES} Qt5::Widgets Qt5::Concurrent Qt5::Charts)
add_dependencies(atom_rviz_calibration_panel ${PROJECT_NAME}_generate_messages_cpp ${catkin_EXPORTED_TARGETS})

install(TARGETS atom_rviz_calibration_panel
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
