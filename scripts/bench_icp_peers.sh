#!/bin/bash
# Side-by-side ICP benchmark: exports the bench pairs (simulated 64x48, 7-Scenes, LiDAR) with
# build/bin/icp_bench --export, runs Open3D point-to-plane (Debian python3-open3d, /usr/bin/python3,
# one thread) and with --pcl PCL IterativeClosestPointWithNormals on the same clouds, and prints
# one table (ms per call, errors, ratio ours/peer).
#   scripts/bench_icp_peers.sh [--build DIR] [--pcl] [--pairs N] [--no-install]
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
build="$repo/build"; pcl=0; pairs=100; install=1
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$2; shift 2;;
    --pcl) pcl=1; shift;;
    --pairs) pairs=$2; shift 2;;
    --no-install) install=0; shift;;
    *) echo "usage: $0 [--build DIR] [--pcl] [--pairs N] [--no-install]" >&2; exit 2;;
  esac
done
bench="$build/bin/icp_bench"
[ -x "$bench" ] || { echo "$bench not found: build the icp_bench target first" >&2; exit 1; }
if [ $install = 1 ]; then
  if ! /usr/bin/python3 -c "import open3d" 2>/dev/null; then
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq python3-open3d >/dev/null
  fi
  if [ $pcl = 1 ] && [ ! -d /usr/include/pcl-1.13 ]; then
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libpcl-dev >/dev/null
  fi
fi
work=$(mktemp -d /tmp/icp_peers.XXXXXX)
trap 'rm -rf "$work"' EXIT
echo "exporting pairs to $work" >&2
"$bench" --export "$work/pairs" --pairs "$pairs" --skip-odometry > "$work/ours.txt"
cat "$work/ours.txt" >&2
export OMP_NUM_THREADS=1
peers=()
echo "running Open3D point-to-plane" >&2
/usr/bin/python3 "$repo/scripts/peers/open3d_icp.py" "$work/pairs" plain > "$work/open3d.txt"
peers+=("open3d p2plane=$work/open3d.txt")
/usr/bin/python3 "$repo/scripts/peers/open3d_icp.py" "$work/pairs" tukey > "$work/open3d_tukey.txt"
peers+=("open3d p2plane tukey=$work/open3d_tukey.txt")
if [ $pcl = 1 ]; then
  echo "building and running PCL IterativeClosestPointWithNormals" >&2
  g++ -O2 -std=c++17 "$repo/scripts/peers/pcl_icp.cc" -o "$work/pcl_icp" -I/usr/include/pcl-1.13 -I/usr/include/eigen3 \
    -lpcl_registration -lpcl_search -lpcl_kdtree -lpcl_common -lflann_cpp -llz4 2>&1 | tail -5 >&2
  "$work/pcl_icp" "$work/pairs" > "$work/pcl.txt"
  peers+=("pcl icp-with-normals=$work/pcl.txt")
fi
/usr/bin/python3 "$repo/scripts/peers/compare.py" "$work/pairs" "${peers[@]}"
