# The libFuzzer targets (scripts/fuzz.sh builds this as its own small project in build-fuzz/):
# only the reader sources are compiled, with clang and -fsanitize=fuzzer,address,undefined.
cmake_minimum_required(VERSION 3.20)
project(tofslam_fuzz CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
get_filename_component(ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc calib3d features2d)
find_package(yaml-cpp REQUIRED)
find_package(JPEG REQUIRED)
find_package(PNG REQUIRED)

set(SAN -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
set(SAN_LIB -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer)

# The readers: text tables, YAML, run directories, images, trajectories, encoder lines, g2o,
# MR.CLAM.
set(READER_SOURCES
  sensors/atomic_file.cc sensors/interrupt_cleanup.cc sensors/calibration.cc
  sensors/live/encoder_line_protocol.cc sensors/io/encoder_fields.cc
  sensors/encoder_ticks.cc sensors/geometry.cc sensors/io/image_io.cc sensors/io/jpeg_decoder.cc
  sensors/io/jpeg_encoder.cc sensors/io/png_codec.cc
  sensors/landmark_map.cc
  sensors/io/run_config_io.cc sensors/io/run_reader.cc sensors/text_table.cc sensors/io/tum_io.cc
  sensors/yaml_fields.cc sensors/io/odometry_increments.cc backend/pose_graph.cc
  backend/mrclam_dataset.cc backend/measurement_models.cc)
list(TRANSFORM READER_SOURCES PREPEND ${ROOT}/)
add_library(fuzz_readers STATIC ${READER_SOURCES})
target_include_directories(fuzz_readers PUBLIC ${ROOT})
target_compile_options(fuzz_readers PRIVATE ${SAN_LIB})
target_link_libraries(fuzz_readers PUBLIC Eigen3::Eigen yaml-cpp ${OpenCV_LIBS} JPEG::JPEG PNG::PNG)

set(TARGETS run_yaml index_files landmarks encoder_lines g2o tum mrclam png_header)

# The ROS bag import, when Debian's ROS 1 bag libraries are installed (librosbag itself is not
# instrumented: a crash inside it still stops the fuzzer, a bad read it does not see).
include(${ROOT}/cmake/TofslamRos1.cmake)
if(ROSBAG_FOUND)
  tofslam_ros1_target()
  set(ROSBAG_SOURCES sensors/io/rosbag/rosbag_import.cc sensors/io/rosbag/rosbag_tf_tree.cc
    sensors/io/rosbag/rosbag_record_check.cc sensors/io/rosbag/rosbag_message_check.cc
    sensors/io/run_writer.cc sensors/io/staging_dir.cc)
  list(TRANSFORM ROSBAG_SOURCES PREPEND ${ROOT}/)
  add_library(fuzz_rosbag_lib STATIC ${ROSBAG_SOURCES})
  target_compile_options(fuzz_rosbag_lib PRIVATE ${SAN_LIB})
  target_compile_definitions(fuzz_rosbag_lib PRIVATE TOFSLAM_HAVE_ROSBAG)
  target_link_libraries(fuzz_rosbag_lib PUBLIC fuzz_readers tofslam_ros1)
  list(APPEND TARGETS rosbag)
else()
  message(STATUS "fuzz_rosbag: off (no ROS 1 bag libraries)")
endif()

# The pipeline's --config reader needs the Validate() of every stage's config, i.e. all of
# frontend/ and the map. The frontend is compiled at -O0 (with the sanitizers: about 1.5 min on 2
# cores, against over 10 at -O1).
find_package(apriltag REQUIRED)
find_package(octomap REQUIRED)
find_package(nanoflann REQUIRED)
find_package(TBB REQUIRED)
file(GLOB FRONTEND_SOURCES ${ROOT}/frontend/*.cc)
set(CONFIG_SOURCES apps/pipeline/pipeline_config.cc apps/pipeline/loop_closing_config.cc
  backend/global_graph_config.cc backend/estimator_config.cc
  backend/estimator_config_io.cc map/color_voxel_map.cc map/occupancy_grid.cc sensors/config_fields.cc
  sensors/covariance.cc)
list(TRANSFORM CONFIG_SOURCES PREPEND ${ROOT}/)
add_library(fuzz_config STATIC ${CONFIG_SOURCES} ${FRONTEND_SOURCES})
target_compile_options(fuzz_config PRIVATE ${SAN_LIB})
set_source_files_properties(${FRONTEND_SOURCES} PROPERTIES COMPILE_OPTIONS "-O0;-g0")
target_link_libraries(fuzz_config PUBLIC fuzz_readers apriltag::apriltag octomap octomath
                      nanoflann::nanoflann TBB::tbb ${OpenCV_LIBS})
list(APPEND TARGETS pipeline_config)

foreach(t ${TARGETS})
  add_executable(fuzz_${t} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${t}.cc)
  target_compile_options(fuzz_${t} PRIVATE ${SAN})
  target_link_options(fuzz_${t} PRIVATE ${SAN})
  if(t STREQUAL "pipeline_config")
    target_link_libraries(fuzz_${t} PRIVATE fuzz_config)
  elseif(t STREQUAL "rosbag")
    target_link_libraries(fuzz_${t} PRIVATE fuzz_rosbag_lib)
  else()
    target_link_libraries(fuzz_${t} PRIVATE fuzz_readers)
  endif()
endforeach()
