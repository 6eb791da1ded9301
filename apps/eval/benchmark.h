// slam_benchmark: every mode on every run, one slam_offline process each (so per-mode time and
// memory are honest; apps/eval/child_process.h, no shell), MR.CLAM entries through
// mrclam_benchmark's report.json, then one table (Markdown + CSV) and PNG plots.
#pragma once

#include <string>
#include <vector>

namespace tofslam::pipeline {

struct BenchmarkOptions {
  std::vector<std::string> runs;  // "DIR" or "name=DIR"
  std::vector<std::string> modes = {"odometry", "icp", "kf", "window"};
  std::string out_dir = "bench_out";
  std::string config_path;
  bool with_map = false;
  std::string slam_offline;  // path of slam_offline; empty: next to this executable
  // A suite (datasets/benchmark.yaml): runs to simulate or import first, with their modes.
  std::string suite_path;
  std::string runs_dir = "datasets/runs";  // where suite runs are generated (cached)
};

// One entry of a suite, after preparation.
struct BenchmarkRun {
  std::string name;
  std::string dir;                 // run directory (empty for mrclam entries)
  std::vector<std::string> modes;  // empty: BenchmarkOptions::modes
  std::string mrclam_dir;          // MR.CLAM: run mrclam_benchmark instead of slam_offline
  int mrclam_robot = 1;
  std::string config_path;  // this run's pipeline config (overrides BenchmarkOptions')
};

// Reads a suite YAML and simulates / imports what is missing into runs_dir. Entries:
//   - {name: N, scenario: corridor_loop, seed: 1, args: ["--slip-burst", "30,5,0.3"], modes: [...]}
//   - {name: N, import_7scenes: ../shared/data/7scenes_redkitchen_seq01, modes: [icp, window]}
//   - {name: N, run: DIR}
//   - any entry may add `config: FILE` (a pipeline config for its slam_offline runs, e.g. tags off)
//   - {name: N, mrclam: ../shared/data/utias_mrclam_dataset6, robot: 1}
// Paths are relative to the suite file's folder's parent (the repository root). Entries whose
// data is absent are skipped with a message.
std::vector<BenchmarkRun> PrepareSuite(const std::string& suite_path, const std::string& runs_dir,
                                       const std::string& bin_dir);

std::vector<std::string> SplitCommaList(const std::string& s);

// Returns the process exit status (0 when every run and mode produced a report).
int RunBenchmark(const BenchmarkOptions& options);

}  // namespace tofslam::pipeline
