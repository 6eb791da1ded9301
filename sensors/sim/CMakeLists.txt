# tofslam_sim: the simulator (scene, robot motion, ToF and colour rendering, run writing). It links
# AprilTag only for the tag36h11 bitmaps, so the rendered tags are the library's own.
find_package(apriltag REQUIRED)
file(GLOB TOFSLAM_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(tofslam_sim STATIC ${TOFSLAM_SIM_SOURCES})
target_link_libraries(tofslam_sim PUBLIC tofslam_sensors_io
                      PRIVATE ${OpenCV_LIBS} apriltag::apriltag apriltag::apriltag-utils)
target_compile_definitions(tofslam_sim PRIVATE
  TOFSLAM_SCENARIO_DIR="${CMAKE_SOURCE_DIR}/datasets/scenarios")
tofslam_warnings(tofslam_sim)
