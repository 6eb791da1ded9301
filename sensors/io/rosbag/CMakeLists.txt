# tofslam_rosbag: ROS 1 bag import (run_import --format rosbag) and export (--rosbag-out) on Debian's librosbag-dev and the
# message packages, found without catkin (Debian's rosbag CMake config wants it). Optional: when
# they are missing the library keeps its API and reports "built without ROS bag support".
set(TOFSLAM_ROSBAG_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/rosbag_import.cc ${CMAKE_CURRENT_SOURCE_DIR}/rosbag_export.cc)
include(${PROJECT_SOURCE_DIR}/cmake/TofslamRos1.cmake)
option(TOFSLAM_WITH_ROSBAG "ROS 1 bag import when librosbag-dev is installed" ON)
if(ROSBAG_FOUND AND TOFSLAM_WITH_ROSBAG)
  list(APPEND TOFSLAM_ROSBAG_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/rosbag_tf_tree.cc
       ${CMAKE_CURRENT_SOURCE_DIR}/rosbag_record_check.cc ${CMAKE_CURRENT_SOURCE_DIR}/rosbag_message_check.cc)
endif()
add_library(tofslam_rosbag STATIC ${TOFSLAM_ROSBAG_SOURCES})
target_link_libraries(tofslam_rosbag PUBLIC tofslam_sensors_io)
tofslam_warnings(tofslam_rosbag)
if(ROSBAG_FOUND AND TOFSLAM_WITH_ROSBAG)
  message(STATUS "ROS bags: ${ROSBAG_LIB_rosbag_storage} (run_import --format rosbag, --rosbag-out)")
  set(TOFSLAM_HAVE_ROSBAG ON CACHE INTERNAL "ROS bag import is built")
  # The ROS 1 headers and libraries, for this library and the import benchmark only.
  tofslam_ros1_target()
  target_compile_definitions(tofslam_rosbag PRIVATE TOFSLAM_HAVE_ROSBAG)
  target_link_libraries(tofslam_rosbag PRIVATE tofslam_ros1)
else()
  message(STATUS "ROS bags: off (install librosbag-dev libsensor-msgs-dev libnav-msgs-dev "
                 "libgeometry-msgs-dev libtf2-msgs-dev libvisualization-msgs-dev): run_import --format rosbag "
                 "and slam_offline --rosbag-out report it is missing")
  set(TOFSLAM_HAVE_ROSBAG OFF CACHE INTERNAL "ROS bag import is built")
endif()
