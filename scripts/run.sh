#!/usr/bin/env bash
# The main job: install what is missing, build, simulate the default run (corridor_loop, seed 1)
# when it is not there yet, run slam_offline on it and say where the outputs are.
#   scripts/run.sh [OUT_DIR]        (default: out/corridor_loop)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
BIN=build/bin
RUN=datasets/runs/corridor_loop_seed1
OUT=${1:-out/corridor_loop}
if [ ! -f "$RUN/depth.txt" ]; then
  echo "run.sh: simulating the default run into $RUN" >&2
  rm -rf "$RUN.partial"
  "$BIN/tofslam_simulate" --scenario corridor_loop --seed 1 --out "$RUN.partial"
  rm -rf "$RUN" && mv "$RUN.partial" "$RUN"
fi
"$BIN/run_info" "$RUN"
"$BIN/slam_offline" "$RUN" --mode window --threads 2 --out "$OUT"
echo
echo "Outputs in $OUT/:"
echo "  trajectory.tum keyframes.tum   poses (TUM format)"
echo "  map.bt map.ot map.ply          coloured voxel map (octovis, octomap_server, MeshLab)"
echo "  map_top.png map_side.png       renderings of map and trajectory"
echo "  map_grid.pgm map_grid.yaml     2D occupancy grid (ROS map_server), map_grid.png its picture"
echo "  report.json                    timings, factor counts, rejections, ATE/RPE"
