# Every apps/<name>_main.cc becomes build/bin/<name>. Mains are thin: parse, validate, Run().
# Shared app code (the pipeline) lives in apps/pipeline/ as tofslam_pipeline; evaluation and the
# benchmark in apps/eval/ as tofslam_eval.
set(TOFSLAM_APP_LIBS ${TOFSLAM_LIBS})
add_subdirectory(eval)  # tofslam_eval
list(PREPEND TOFSLAM_APP_LIBS tofslam_eval)
add_subdirectory(view)  # tofslam_view: the browser view (issue 16)
list(PREPEND TOFSLAM_APP_LIBS tofslam_view)
file(GLOB pipeline_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/*.cc)
if(pipeline_sources)
  add_library(tofslam_pipeline STATIC ${pipeline_sources})
  target_link_libraries(tofslam_pipeline PUBLIC ${TOFSLAM_APP_LIBS} nlohmann_json::nlohmann_json
                        Threads::Threads PRIVATE ${OpenCV_LIBS})
  tofslam_warnings(tofslam_pipeline)
  list(PREPEND TOFSLAM_APP_LIBS tofslam_pipeline)
endif()
file(GLOB mains CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_main.cc)
foreach(src ${mains})
  get_filename_component(name ${src} NAME_WE)
  string(REGEX REPLACE "_main$" "" app ${name})
  add_executable(${app} ${src})
  target_link_libraries(${app} PRIVATE ${TOFSLAM_APP_LIBS} CLI11::CLI11 nlohmann_json::nlohmann_json
                        ${OpenCV_LIBS} Threads::Threads)
  tofslam_warnings(${app})
endforeach()
