# tofslam_map: coloured voxel map on octomap::ColorOcTree, exports and PNG renderings.
# OctoMap types never appear in a header outside this folder.
find_package(octomap REQUIRED)
file(GLOB TOFSLAM_MAP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
if(NOT TOFSLAM_MAP_SOURCES)
  return()
endif()
add_library(tofslam_map STATIC ${TOFSLAM_MAP_SOURCES})
target_link_libraries(tofslam_map PUBLIC tofslam_sensors_io PRIVATE octomap octomath ${OpenCV_LIBS})
tofslam_warnings(tofslam_map)
