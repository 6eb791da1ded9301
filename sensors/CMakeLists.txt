# sensors/ by role (each folder one library; a library links only what it needs):
#   tofslam_sensors       sensors/*.cc   the vocabulary: geometry, measurements, clouds, images,
#                                        calibration, landmark maps, config fields, atomic files.
#                                        Eigen and yaml-cpp only: the backend links nothing else.
#   tofslam_sensors_io    sensors/io/    run directories, images (OpenCV, libjpeg), TUM files,
#                                        importers; tofslam_rosbag in io/rosbag/ (optional ROS 1)
#   tofslam_sensors_live  sensors/live/  sources: replay, V4L2 colour, OpenNI2, serial/UDP encoders
#   tofslam_sim           sensors/sim/   the simulator
# Evaluation (metrics, plots, run summaries, the benchmark) is apps/eval/.
file(GLOB TOFSLAM_SENSORS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(tofslam_sensors STATIC ${TOFSLAM_SENSORS_SOURCES})
target_include_directories(tofslam_sensors PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(tofslam_sensors PUBLIC Eigen3::Eigen yaml-cpp)
tofslam_warnings(tofslam_sensors)
add_subdirectory(io)
add_subdirectory(live)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/sim/CMakeLists.txt)
  add_subdirectory(sim)
endif()
