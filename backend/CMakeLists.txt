# tofslam_backend: estimators (sliding-window smoother, Kalman filter, dead reckoning) and batch
# pose-graph optimization. Ceres only here; no OpenCV, no OctoMap.
find_package(Ceres REQUIRED)
file(GLOB TOFSLAM_BACKEND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
if(NOT TOFSLAM_BACKEND_SOURCES)
  return()
endif()
add_library(tofslam_backend STATIC ${TOFSLAM_BACKEND_SOURCES})
target_link_libraries(tofslam_backend PUBLIC tofslam_sensors PRIVATE Ceres::ceres)
tofslam_warnings(tofslam_backend)
