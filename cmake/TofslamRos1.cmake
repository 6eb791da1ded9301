# Debian's ROS 1 bag and message libraries, found without catkin (Debian's rosbag CMake config
# wants it). Sets ROSBAG_FOUND and ROSBAG_LIBRARIES; tofslam_ros1_target() makes the INTERFACE
# target tofslam_ros1 with their headers and libraries. Used by sensors/io/rosbag and test/fuzz.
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
set(ROSBAG_LIB_NAMES rosbag_storage roscpp_serialization rostime cpp_common console_bridge roslz4 bz2)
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

function(tofslam_ros1_target)
  add_library(tofslam_ros1 INTERFACE)
  target_include_directories(tofslam_ros1 SYSTEM INTERFACE ${ROSBAG_INCLUDE_DIR} ${ROS_MSGS_INCLUDE_DIR}
    ${TF2_MSGS_INCLUDE_DIR} ${NAV_MSGS_INCLUDE_DIR} ${VISUALIZATION_MSGS_INCLUDE_DIR} ${ROS_PLUGINLIB_DIR}
    ${ROS_CLASS_LOADER_DIR} ${ROS_RCPPUTILS_DIR} ${ROS_RCUTILS_DIR} ${ROS_AMENT_INDEX_DIR})
  target_link_libraries(tofslam_ros1 INTERFACE ${ROSBAG_LIBRARIES})
endfunction()
