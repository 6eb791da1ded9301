# tofslam_rosbag: ROS 1 bag import (run_import --format rosbag) and export (--rosbag-out) on Debian's librosbag-dev and the
# message packages, found without catkin (Debian's rosbag CMake config wants it). Optional: when
# they are missing the library keeps its API and reports "built without ROS bag support".
set(TOFSLAM_ROSBAG_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/rosbag_import.cc ${CMAKE_CURRENT_SOURCE_DIR}/rosbag_export.cc)
find_path(ROSBAG_INCLUDE_DIR rosbag/bag.h)
find_path(ROS_MSGS_INCLUDE_DIR NAMES sensor_msgs/Image.h nav_msgs/Odometry.h geometry_msgs/PoseStamped.h)
find_path(TF2_MSGS_INCLUDE_DIR tf2_msgs/TFMessage.h)
find_path(NAV_MSGS_INCLUDE_DIR nav_msgs/Odometry.h)
find_path(VISUALIZATION_MSGS_INCLUDE_DIR visualization_msgs/MarkerArray.h)
# rosbag/bag.h includes pluginlib, which Debian installs one folder deeper, with its ROS 2 helpers.
find_path(ROS_PLUGINLIB_DIR pluginlib/class_loader.hpp PATH_SUFFIXES pluginlib)
find_path(ROS_CLASS_LOADER_DIR class_loader/class_loader.hpp PATH_SUFFIXES class_loader)
find_path(ROS_RCPPUTILS_DIR rcpputils/shared_library.hpp PATH_SUFFIXES rcpputils)
find_path(ROS_RCUTILS_DIR rcutils/types.h PATH_SUFFIXES rcutils)
find_path(ROS_AMENT_INDEX_DIR ament_index_cpp/get_package_prefix.hpp PATH_SUFFIXES ament_index_cpp)
set(ROSBAG_LIB_NAMES rosbag_storage roscpp_serialization rostime cpp_common console_bridge roslz4)
set(ROSBAG_LIBRARIES "")
set(ROSBAG_FOUND ON)
foreach(name ${ROSBAG_LIB_NAMES})
  find_library(ROSBAG_LIB_${name} ${name})
  if(ROSBAG_LIB_${name})
    list(APPEND ROSBAG_LIBRARIES ${ROSBAG_LIB_${name}})
  else()
    set(ROSBAG_FOUND OFF)
  endif()
endforeach()
foreach(dir ROSBAG_INCLUDE_DIR ROS_MSGS_INCLUDE_DIR TF2_MSGS_INCLUDE_DIR NAV_MSGS_INCLUDE_DIR
    VISUALIZATION_MSGS_INCLUDE_DIR ROS_PLUGINLIB_DIR
    ROS_CLASS_LOADER_DIR ROS_RCPPUTILS_DIR ROS_RCUTILS_DIR ROS_AMENT_INDEX_DIR)
  if(NOT ${dir})
    set(ROSBAG_FOUND OFF)
  endif()
endforeach()
option(TOFSLAM_WITH_ROSBAG "ROS 1 bag import when librosbag-dev is installed" ON)
if(ROSBAG_FOUND AND TOFSLAM_WITH_ROSBAG)
  list(APPEND TOFSLAM_ROSBAG_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/rosbag_tf_tree.cc)
endif()
add_library(tofslam_rosbag STATIC ${TOFSLAM_ROSBAG_SOURCES})
target_link_libraries(tofslam_rosbag PUBLIC tofslam_sensors)
tofslam_warnings(tofslam_rosbag)
if(ROSBAG_FOUND AND TOFSLAM_WITH_ROSBAG)
  message(STATUS "ROS bags: ${ROSBAG_LIB_rosbag_storage} (run_import --format rosbag, --rosbag-out)")
  set(TOFSLAM_HAVE_ROSBAG ON CACHE INTERNAL "ROS bag import is built")
  # The ROS 1 headers and libraries, for this library and the import benchmark only.
  add_library(tofslam_ros1 INTERFACE)
  target_include_directories(tofslam_ros1 SYSTEM INTERFACE ${ROSBAG_INCLUDE_DIR} ${ROS_MSGS_INCLUDE_DIR}
    ${TF2_MSGS_INCLUDE_DIR} ${NAV_MSGS_INCLUDE_DIR} ${VISUALIZATION_MSGS_INCLUDE_DIR} ${ROS_PLUGINLIB_DIR}
    ${ROS_CLASS_LOADER_DIR} ${ROS_RCPPUTILS_DIR} ${ROS_RCUTILS_DIR} ${ROS_AMENT_INDEX_DIR})
  target_link_libraries(tofslam_ros1 INTERFACE ${ROSBAG_LIBRARIES})
  target_compile_definitions(tofslam_rosbag PRIVATE TOFSLAM_HAVE_ROSBAG)
  target_link_libraries(tofslam_rosbag PRIVATE tofslam_ros1)
else()
  message(STATUS "ROS bags: off (install librosbag-dev libsensor-msgs-dev libnav-msgs-dev "
                 "libgeometry-msgs-dev libtf2-msgs-dev libvisualization-msgs-dev): run_import --format rosbag "
                 "and slam_offline --rosbag-out report it is missing")
  set(TOFSLAM_HAVE_ROSBAG OFF CACHE INTERNAL "ROS bag import is built")
endif()
