# tofslam_sensors_live: live sources behind one interface (source.h): a run replayed in real time,
# OpenCV's V4L2 capture for colour cameras, OpenNI2 (libopenni2-dev, no CMake config) for depth
# cameras, wheel encoders on a serial line or UDP. Without OpenNI2 the openni2 source reports
# "built without OpenNI2". (find_package overwrites OpenCV_LIBS with the components asked for:
# keep the top-level list.)
file(GLOB TOFSLAM_SENSORS_LIVE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(tofslam_sensors_live STATIC ${TOFSLAM_SENSORS_LIVE_SOURCES})
set(TOFSLAM_OPENCV_LIBS_SAVED ${OpenCV_LIBS})
find_package(OpenCV 4 REQUIRED COMPONENTS videoio)
set(OpenCV_LIBS ${TOFSLAM_OPENCV_LIBS_SAVED})
target_link_libraries(tofslam_sensors_live PUBLIC tofslam_sensors_io
                      PRIVATE ${OpenCV_LIBS} opencv_videoio Threads::Threads)
tofslam_warnings(tofslam_sensors_live)
find_path(OPENNI2_INCLUDE_DIR OpenNI.h PATH_SUFFIXES openni2)
find_library(OPENNI2_LIBRARY NAMES OpenNI2)
if(OPENNI2_INCLUDE_DIR AND OPENNI2_LIBRARY)
  message(STATUS "OpenNI2: ${OPENNI2_LIBRARY}")
  target_compile_definitions(tofslam_sensors_live PRIVATE TOFSLAM_HAVE_OPENNI2)
  target_include_directories(tofslam_sensors_live SYSTEM PRIVATE ${OPENNI2_INCLUDE_DIR})
  target_link_libraries(tofslam_sensors_live PRIVATE ${OPENNI2_LIBRARY})
else()
  message(STATUS "OpenNI2 not found (libopenni2-dev): the openni2 source is disabled")
endif()
