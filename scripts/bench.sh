#!/usr/bin/env bash
# The benchmark suite (datasets/benchmark.yaml): simulates / imports its runs once (cached in
# datasets/runs/), runs every mode on every run and writes OUT/results.{md,csv} and plots.
#   scripts/bench.sh [OUT]     (default: bench_out/)
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-bench_out}
scripts/setup.sh
build/bin/slam_benchmark --suite datasets/benchmark.yaml --out "$OUT"
echo "bench.sh: table in $OUT/results.md, CSV in $OUT/results.csv, plots in $OUT/" >&2
