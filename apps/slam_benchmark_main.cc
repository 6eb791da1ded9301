// slam_benchmark RUN... [--modes odometry,icp,kf,window] [--out DIR]
// Runs every mode on every run through the same pipeline (one slam_offline process per run and
// mode, so timings and peak memory are per mode), and writes results.md, results.csv and plots.
#include <CLI/CLI.hpp>
#include <iostream>

#include "apps/eval/benchmark.h"
#include "apps/pipeline/allocator_policy.h"
#include "sensors/interrupt_cleanup.h"

int main(int argc, char** argv) {
  tofslam::pipeline::KeepFreedMemoryForReuse();
  tofslam::InstallInterruptCleanup();  // no orphan temporary files on SIGINT / SIGTERM
  CLI::App app{"Compare estimator modes on runs: ATE/RPE, timing, memory; tables and plots"};
  tofslam::pipeline::BenchmarkOptions o;
  std::string modes = "odometry,icp,kf,window";
  app.add_option("RUN", o.runs, "run directories (name=DIR to label one)");
  app.add_option("--suite", o.suite_path, "suite YAML (datasets/benchmark.yaml)");
  app.add_option("--runs-dir", o.runs_dir, "where suite runs are generated")->capture_default_str();
  app.add_option("--modes", modes, "comma-separated modes")->capture_default_str();
  app.add_option("--out", o.out_dir, "output directory")->capture_default_str();
  app.add_option("--config", o.config_path, "pipeline configuration YAML for every run");
  app.add_flag("--with-map", o.with_map, "also build the voxel map (slower)");
  CLI11_PARSE(app, argc, argv);
  o.modes = tofslam::pipeline::SplitCommaList(modes);
  if (o.runs.empty() && o.suite_path.empty()) {
    std::cerr << "slam_benchmark: give run directories or --suite FILE\n";
    return 2;
  }
  try {
    return tofslam::pipeline::RunBenchmark(o);
  } catch (const std::exception& e) {
    std::cerr << "slam_benchmark: " << e.what() << "\n";
    return 1;
  }
}
