# tofslam_frontend: depth to cloud, ICP, wheel odometry, AprilTags, calibration, colouring.
# Links no Ceres (DESIGN.md layers).
# apriltagConfig.cmake makes apriltag::apriltag GLOBAL but not apriltag::apriltag-utils, so a second
# find_package after sensors/sim's fails ("some but not all targets defined"): find it only once.
if(NOT TARGET apriltag::apriltag)
  find_package(apriltag REQUIRED)
endif()
find_package(nanoflann REQUIRED)
file(GLOB TOFSLAM_FRONTEND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
if(NOT TOFSLAM_FRONTEND_SOURCES)
  return()
endif()
add_library(tofslam_frontend STATIC ${TOFSLAM_FRONTEND_SOURCES})
target_link_libraries(tofslam_frontend PUBLIC tofslam_sensors_io PRIVATE ${OpenCV_LIBS}
                      apriltag::apriltag nanoflann::nanoflann)
tofslam_warnings(tofslam_frontend)
# The plane-fit batch vectorizes only when its square roots need not set errno and its divisions
# may run on lanes whose result a select then drops (no floating-point traps are enabled).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/plane_fit.cc PROPERTIES
                            COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
