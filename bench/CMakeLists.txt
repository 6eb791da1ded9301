# Benchmarks (speed lives here, not in tests): every bench/<name>_bench.cc becomes
# build/bin/<name>_bench, linked with Google Benchmark and every tofslam library.
file(GLOB benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cc)
foreach(src ${benches})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE ${TOFSLAM_APP_LIBS} benchmark::benchmark ${OpenCV_LIBS}
                        Threads::Threads)
  target_compile_definitions(${name} PRIVATE
    TOFSLAM_SHARED_DATA="${CMAKE_SOURCE_DIR}/../shared/data"
    TOFSLAM_DATASETS="${CMAKE_SOURCE_DIR}/datasets")
  tofslam_warnings(${name})
endforeach()
# ROS bag import speed (issue 17): needs the ROS 1 headers to write its generated bag.
if(TARGET tofslam_ros1)
  add_executable(rosbag_import_bench ${CMAKE_CURRENT_SOURCE_DIR}/rosbag/rosbag_import_bench.cc)
  target_link_libraries(rosbag_import_bench PRIVATE ${TOFSLAM_APP_LIBS} tofslam_ros1)
  tofslam_warnings(rosbag_import_bench)
endif()
