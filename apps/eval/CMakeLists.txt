# tofslam_eval: how a run is judged and shown, apart from how it is produced: ATE/RPE with the TUM
# definitions, run summaries, PNG plots, and the benchmark (its cells are child processes).
file(GLOB TOFSLAM_EVAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(tofslam_eval STATIC ${TOFSLAM_EVAL_SOURCES})
target_link_libraries(tofslam_eval PUBLIC tofslam_sensors_io
                      PRIVATE ${OpenCV_LIBS} nlohmann_json::nlohmann_json Threads::Threads)
tofslam_warnings(tofslam_eval)
