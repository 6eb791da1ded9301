#!/usr/bin/env bash
# libFuzzer targets for every reader (test/fuzz/, seed corpus in test/fuzz/corpus/<target>/).
#   scripts/fuzz.sh TARGET SECONDS     build build-fuzz/ and fuzz one target for SECONDS
#   scripts/fuzz.sh --all SECONDS      every target, SECONDS each, two at a time (CI: 60)
#   scripts/fuzz.sh --list             the targets
# Installs clang and libclang-rt-14-dev when missing (only this script needs them). New inputs
# found go to build-fuzz/corpus/<target>/ (not the repo); a crash stops with the reproducer in
# build-fuzz/findings/ and a non-zero exit.
set -euo pipefail
cd "$(dirname "$0")/.."
# rosbag is in --all when the ROS 1 bag libraries are installed (test/fuzz/CMakeLists.txt says so).
TARGETS=(run_yaml index_files landmarks encoder_lines g2o tum mrclam png_header pipeline_config)
ALL_TARGETS=("${TARGETS[@]}" rosbag)

if [ "${1:-}" = "--list" ]; then printf '%s\n' "${ALL_TARGETS[@]}"; exit 0; fi
if [ $# -ne 2 ]; then
  echo "usage: scripts/fuzz.sh TARGET|--all SECONDS   (targets: ${ALL_TARGETS[*]})" >&2
  exit 2
fi
WHAT=$1
SECONDS_EACH=$2
[[ "$SECONDS_EACH" =~ ^[0-9]+$ ]] || { echo "fuzz.sh: SECONDS must be a whole number" >&2; exit 2; }

missing=()
for p in clang libclang-rt-14-dev; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "fuzz: installing ${missing[*]}" >&2
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
fi
scripts/setup.sh --deps-only

BUILD=build-fuzz
if [ ! -f "$BUILD/CMakeCache.txt" ]; then
  # -O1 -g1: quick to build, still fast enough to fuzz; sanitizer reports with file:line.
  CXX=clang++ cmake -S test/fuzz -B "$BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1" >&2
fi
if cmake --build "$BUILD" --target help 2>/dev/null | grep -w fuzz_rosbag >/dev/null; then
  TARGETS+=(rosbag)
else
  echo "fuzz: rosbag target off (no ROS 1 bag libraries; scripts/setup.sh installs them)" >&2
fi
if [ "$WHAT" = "--all" ]; then
  cmake --build "$BUILD" -j"${TOFSLAM_JOBS:-2}" --target $(printf 'fuzz_%s ' "${TARGETS[@]}") >&2
  run=("${TARGETS[@]}")
else
  printf '%s\n' "${ALL_TARGETS[@]}" | grep -qx "$WHAT" || { echo "fuzz.sh: unknown target $WHAT" >&2; exit 2; }
  cmake --build "$BUILD" -j"${TOFSLAM_JOBS:-2}" --target "fuzz_$WHAT" >&2
  run=("$WHAT")
fi

# One target for SECONDS_EACH; its result line on stdout, a failure marked in $BUILD/failed/.
fuzz_one() {
  local t=$1 corpus="$BUILD/corpus/$1" log="$BUILD/fuzz_$1.log" max_len=4096 lsan=""
  mkdir -p "$corpus" "$BUILD/findings/$t"
  if [ "$t" = "rosbag" ]; then
    max_len=65536  # a bag's connection records hold the message definitions
    lsan="suppressions=$PWD/test/fuzz/lsan_librosbag.supp"
  fi
  # -rss_limit_mb: a reader that allocates what a header announces is a finding, not an OOM kill;
  # -timeout: one input taking over 5 s is a hang.
  if ! LSAN_OPTIONS="$lsan" "$BUILD/fuzz_$t" "$corpus" "test/fuzz/corpus/$t" \
      -max_total_time="$SECONDS_EACH" -rss_limit_mb=1024 -timeout=5 -max_len=$max_len \
      -artifact_prefix="$BUILD/findings/$t/" -print_final_stats=1 > "$log" 2>&1; then
    echo "fuzz: $t FAILED (reproducer in $BUILD/findings/$t/, log $log):" >&2
    grep -E "ERROR|FINDING|SUMMARY|runtime error|uncaught" "$log" | head -5 >&2 || true
    touch "$BUILD/failed/$t"
  fi
  local execs
  execs=$(grep -oE "stat::number_of_executed_units: *[0-9]+" "$log" | grep -oE "[0-9]+$" || echo 0)
  echo "fuzz: $t: $execs executions in ${SECONDS_EACH} s"
}

# The targets run TOFSLAM_JOBS at a time (each fuzzer is one process on one core).
rm -rf "$BUILD/failed"
mkdir -p "$BUILD/failed"
for t in "${run[@]}"; do
  while [ "$(jobs -rp | wc -l)" -ge "${TOFSLAM_JOBS:-2}" ]; do wait -n || true; done
  fuzz_one "$t" &
done
wait
if [ -n "$(ls "$BUILD/failed")" ]; then exit 1; fi
exit 0
