# tofslam_sensors: the shared vocabulary (geometry, measurements, calibration, run directories,
# sources). OpenCV stays private: no OpenCV type appears in these headers. The simulator is its
# own library, tofslam_sim in sim/, because it links AprilTag (for the tag bitmaps) and is not
# needed by the backend.
file(GLOB TOFSLAM_SENSORS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(tofslam_sensors STATIC ${TOFSLAM_SENSORS_SOURCES})
target_include_directories(tofslam_sensors PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(tofslam_sensors PUBLIC Eigen3::Eigen yaml-cpp PRIVATE ${OpenCV_LIBS} JPEG::JPEG)
tofslam_warnings(tofslam_sensors)
# Live sources: OpenCV's V4L2 capture for colour cameras, and OpenNI2 (libopenni2-dev, no CMake
# config) for depth cameras; without OpenNI2 the openni2 source reports "built without OpenNI2".
# (find_package overwrites OpenCV_LIBS with the components asked for: keep the top-level list.)
set(TOFSLAM_OPENCV_LIBS_SAVED ${OpenCV_LIBS})
find_package(OpenCV 4 REQUIRED COMPONENTS videoio)
set(OpenCV_LIBS ${TOFSLAM_OPENCV_LIBS_SAVED})
target_link_libraries(tofslam_sensors PRIVATE opencv_videoio Threads::Threads)
find_path(OPENNI2_INCLUDE_DIR OpenNI.h PATH_SUFFIXES openni2)
find_library(OPENNI2_LIBRARY NAMES OpenNI2)
if(OPENNI2_INCLUDE_DIR AND OPENNI2_LIBRARY)
  message(STATUS "OpenNI2: ${OPENNI2_LIBRARY}")
  target_compile_definitions(tofslam_sensors PRIVATE TOFSLAM_HAVE_OPENNI2)
  target_include_directories(tofslam_sensors SYSTEM PRIVATE ${OPENNI2_INCLUDE_DIR})
  target_link_libraries(tofslam_sensors PRIVATE ${OPENNI2_LIBRARY})
else()
  message(STATUS "OpenNI2 not found (libopenni2-dev): the openni2 source is disabled")
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/sim/CMakeLists.txt)
  add_subdirectory(sim)
endif()
add_subdirectory(rosbag)  # tofslam_rosbag: optional ROS 1 bag import
