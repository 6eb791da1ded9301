# tofslam_view: the live browser view (hub + protocol always; the HTTP/WebSocket server when
# Debian's libcivetweb-dev is found, else the feature is dropped with a message). The page and
# its JavaScript are in web/; three.js comes from Debian's libjs-three (no CDN, no npm).
add_library(tofslam_view STATIC view_hub.cc view_protocol.cc view_server.cc)
target_link_libraries(tofslam_view PUBLIC tofslam_map tofslam_sensors_io nlohmann_json::nlohmann_json
                      Threads::Threads PRIVATE ${OpenCV_LIBS})
target_include_directories(tofslam_view PUBLIC ${CMAKE_SOURCE_DIR})
# Not find_package(civetweb): Debian's config also imports the civetweb executable
# (/usr/bin/civetweb, package `civetweb`) and fails when only libcivetweb-dev is installed.
find_path(CIVETWEB_INCLUDE_DIR civetweb.h)
find_library(CIVETWEB_LIBRARY civetweb)
if(CIVETWEB_INCLUDE_DIR AND CIVETWEB_LIBRARY)
  set(civetweb_FOUND TRUE)
endif()
set(TOFSLAM_THREE_JS_DIR "/usr/share/javascript/three" CACHE PATH "three.js (Debian libjs-three)")
if(civetweb_FOUND AND EXISTS "${TOFSLAM_THREE_JS_DIR}/three.min.js")
  target_link_libraries(tofslam_view PRIVATE ${CIVETWEB_LIBRARY} ${CMAKE_DL_LIBS})
  target_include_directories(tofslam_view PRIVATE ${CIVETWEB_INCLUDE_DIR})
  target_compile_definitions(tofslam_view PRIVATE TOFSLAM_HAVE_CIVETWEB=1
    TOFSLAM_VIEW_WEB_DIR="${CMAKE_CURRENT_SOURCE_DIR}/web"
    TOFSLAM_THREE_JS_DIR="${TOFSLAM_THREE_JS_DIR}")
  set(TOFSLAM_VIEW_SERVER ON CACHE INTERNAL "")
  message(STATUS "view server: ${CIVETWEB_LIBRARY}, three.js from ${TOFSLAM_THREE_JS_DIR}")
else()
  target_compile_definitions(tofslam_view PRIVATE TOFSLAM_HAVE_CIVETWEB=0)
  set(TOFSLAM_VIEW_SERVER OFF CACHE INTERNAL "")
  message(STATUS "view server: OFF (needs libcivetweb-dev and libjs-three; scripts/setup.sh "
                 "installs them): --serve and map_view will say so")
endif()
tofslam_warnings(tofslam_view)
