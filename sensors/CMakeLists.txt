# tofslam_sensors: the shared vocabulary (geometry, measurements, calibration, run directories,
# sources). OpenCV stays private: no OpenCV type appears in these headers. The simulator is its
# own library, tofslam_sim in sim/, because it links AprilTag (for the tag bitmaps) and is not
# needed by the backend.
file(GLOB TOFSLAM_SENSORS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(tofslam_sensors STATIC ${TOFSLAM_SENSORS_SOURCES})
target_include_directories(tofslam_sensors PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(tofslam_sensors PUBLIC Eigen3::Eigen yaml-cpp PRIVATE ${OpenCV_LIBS})
tofslam_warnings(tofslam_sensors)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/sim/CMakeLists.txt)
  add_subdirectory(sim)
endif()
