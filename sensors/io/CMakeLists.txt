# tofslam_sensors_io: readers, writers and importers of the run format (datasets/README.md), TUM
# trajectories and images. OpenCV and libjpeg stay private: no OpenCV type is in these headers.
file(GLOB TOFSLAM_SENSORS_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(tofslam_sensors_io STATIC ${TOFSLAM_SENSORS_IO_SOURCES})
target_link_libraries(tofslam_sensors_io PUBLIC tofslam_sensors PRIVATE ${OpenCV_LIBS} JPEG::JPEG PNG::PNG)
tofslam_warnings(tofslam_sensors_io)
add_subdirectory(rosbag)  # tofslam_rosbag: optional ROS 1 bag import and export
