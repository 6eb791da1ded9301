# One test executable per test file: test/<folder>/<name>_test.cc -> <folder>_<name>_test, linked
# with its folder's library only (and what that library links), so that a layering mistake fails
# to link: test/backend cannot reach OpenCV, test/frontend cannot reach the backend. The frontend's
# tests take their scenes from the simulator; apps/ and view/ are end to end and link everything.
# Tests find ../shared/data through TOFSLAM_SHARED_DATA and the bundled datasets through
# TOFSLAM_DATASETS (compile definitions), and skip when shared data is absent.

find_package(octomap REQUIRED)  # end-to-end tests read the maps back with OctoMap's readers
set(TOFSLAM_TEST_LIBS_sensors tofslam_sensors_live tofslam_sim tofslam_sensors_io tofslam_sensors)
if(TARGET tofslam_rosbag)
  list(PREPEND TOFSLAM_TEST_LIBS_sensors tofslam_rosbag)
endif()
set(TOFSLAM_TEST_LIBS_frontend tofslam_frontend tofslam_sim)
set(TOFSLAM_TEST_LIBS_backend tofslam_backend)
set(TOFSLAM_TEST_LIBS_map tofslam_map)
set(TOFSLAM_TEST_LIBS_eval tofslam_eval)
set(TOFSLAM_TEST_LIBS_apps ${TOFSLAM_APP_LIBS})
set(TOFSLAM_TEST_LIBS_view ${TOFSLAM_APP_LIBS})
foreach(folder sensors frontend backend map eval apps view)
  file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*_test.cc)
  foreach(src ${tests})
    get_filename_component(name ${src} NAME_WE)
    set(target ${folder}_${name})
    add_executable(${target} ${src})
    target_link_libraries(${target} PRIVATE ${TOFSLAM_TEST_LIBS_${folder}} GTest::gtest_main)
    if(NOT folder STREQUAL "backend")
      target_link_libraries(${target} PRIVATE ${OpenCV_LIBS} opencv_imgcodecs octomap octomath)
    endif()
    target_include_directories(${target} PRIVATE ${CMAKE_SOURCE_DIR})
    target_compile_definitions(${target} PRIVATE
      TOFSLAM_SHARED_DATA="${CMAKE_SOURCE_DIR}/../shared/data"
      TOFSLAM_DATASETS="${CMAKE_SOURCE_DIR}/datasets"
      TOFSLAM_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
      $<$<BOOL:${TOFSLAM_SANITIZE}>:TOFSLAM_SANITIZED=1>)
    set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
    tofslam_warnings(${target})
    gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
  endforeach()
endforeach()

# The backend's link closure has no OpenCV and no OpenNI2 (issue 15 item 3): the link line of a
# backend test, linked with the backend alone, names neither (the Makefile generator's link.txt;
# the linker's --as-needed would hide an unused library from ldd).
if(TARGET backend_estimators_test)
  set(_link_txt ${CMAKE_CURRENT_BINARY_DIR}/CMakeFiles/backend_estimators_test.dir/link.txt)
  add_test(NAME backend_link_closure COMMAND /bin/sh -c
           "[ -f \"$0\" ] || { echo \"SKIP: no $0 (not the Makefile generator)\"; exit 0; }; \
            grep -q tofslam_backend \"$0\" || exit 1; \
            if grep -Eo '[^ ]*(opencv|OpenNI2)[^ ]*' \"$0\"; then exit 1; fi"
           ${_link_txt})
  set_tests_properties(backend_link_closure PROPERTIES SKIP_REGULAR_EXPRESSION "SKIP:")
endif()

# The whole tree formatted by .clang-format (skips with a message without clang-format).
add_test(NAME format_check COMMAND ${CMAKE_SOURCE_DIR}/scripts/check_format.sh)
set_tests_properties(format_check PROPERTIES SKIP_REGULAR_EXPRESSION "SKIP:" TIMEOUT 120)

# The browser view end to end (apps/view): Debian's python3-websockets as the client, headless
# Chromium for the page (that test skips with a message when chromium is absent).
if(TOFSLAM_VIEW_SERVER)
  execute_process(COMMAND /usr/bin/python3 -c "import websockets" RESULT_VARIABLE _no_websockets
                  OUTPUT_QUIET ERROR_QUIET)
  if(_no_websockets EQUAL 0)
    add_test(NAME view_server_test COMMAND /usr/bin/python3
             ${CMAKE_CURRENT_SOURCE_DIR}/view/view_server_test.py ${CMAKE_BINARY_DIR}/bin)
    add_test(NAME view_browser_test COMMAND /usr/bin/python3
             ${CMAKE_CURRENT_SOURCE_DIR}/view/view_browser_test.py ${CMAKE_BINARY_DIR}/bin)
    set_tests_properties(view_server_test view_browser_test PROPERTIES TIMEOUT 180)
    set_tests_properties(view_browser_test PROPERTIES SKIP_REGULAR_EXPRESSION "SKIP:")
  else()
    message(STATUS "view tests: OFF (needs python3-websockets; scripts/setup.sh installs it)")
  endif()
endif()

# ROS bag import end to end: bags written by Debian's python3-rosbag from a simulated run.
if(TOFSLAM_HAVE_ROSBAG)
  execute_process(COMMAND /usr/bin/python3 -c "import rosbag, sensor_msgs.msg, nav_msgs.msg, tf2_msgs.msg"
                  RESULT_VARIABLE _no_python_rosbag OUTPUT_QUIET ERROR_QUIET)
  if(_no_python_rosbag EQUAL 0)
    add_test(NAME rosbag_import_test COMMAND /usr/bin/python3
             ${CMAKE_CURRENT_SOURCE_DIR}/sensors/rosbag_import_test.py ${CMAKE_BINARY_DIR}/bin)
    set_tests_properties(rosbag_import_test PROPERTIES TIMEOUT 600)
  else()
    message(STATUS "rosbag tests: OFF (needs python3-rosbag and the python3 message packages; "
                   "scripts/setup.sh --test-deps installs them)")
  endif()
endif()
