#!/usr/bin/env bash
# Installs the Debian packages tofslam needs (only when one is missing), then configures and builds.
#   scripts/setup.sh [--sanitize]     build into build/ (or build-asan/ with --sanitize)
#   scripts/setup.sh --test-deps      also install what only tests need (chromium for the browser
#                                     view test, ~300 MB; python3-rosbag), then build into build/
#   scripts/setup.sh --deps-only      only install the packages (scripts/fuzz.sh builds its own tree)
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(cmake g++ make pkg-config libeigen3-dev libceres-dev libsuitesparse-dev libopencv-dev
  libapriltag-dev liboctomap-dev libnanoflann-dev libcli11-dev libyaml-cpp-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev libopenni2-dev libjpeg62-turbo-dev libpng-dev
  libcivetweb-dev libjs-three python3-websockets  # the browser view (apps/view) and its tests
  librosbag-dev libsensor-msgs-dev libnav-msgs-dev libgeometry-msgs-dev libtf2-msgs-dev
  libvisualization-msgs-dev)  # ROS bags (sensors/io/rosbag)
if [ "${1:-}" = "--test-deps" ]; then
  # chromium: the browser view test; python3-rosbag + messages: the tests write ROS bags;
  # clang-format: the format check.
  PACKAGES+=(chromium clang-format python3-rosbag python3-sensor-msgs python3-nav-msgs python3-geometry-msgs
    python3-tf2-msgs python3-visualization-msgs)
  shift
fi

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}" >&2
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
fi

[ "${1:-}" = "--deps-only" ] && exit 0

BUILD_DIR=build
CMAKE_ARGS=()
if [ "${1:-}" = "--sanitize" ]; then
  BUILD_DIR=build-asan
  # -O1 -g1: sanitizer reports with file:line, at about half the compile time of -O2 -g; the
  # benchmarks measure speed, which a sanitizer build cannot, so they are not built here.
  CMAKE_ARGS+=(-DTOFSLAM_SANITIZE=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo
    "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1" -DTOFSLAM_BUILD_BENCHMARKS=OFF)
fi
JOBS=${TOFSLAM_JOBS:-2}
if [ ! -f "$BUILD_DIR/CMakeCache.txt" ]; then
  cmake -S . -B "$BUILD_DIR" "${CMAKE_ARGS[@]}" >&2
fi
cmake --build "$BUILD_DIR" -j"$JOBS" >&2
