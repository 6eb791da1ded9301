// What `run_info` prints: streams, counts, rates, duration, gaps, calibration, ground truth.
#pragma once

#include <string>
#include <vector>

#include "sensors/io/run_reader.h"

namespace tofslam {

struct StreamSummary {
  std::string name;
  size_t count = 0;
  double first_stamp = 0.0;
  double last_stamp = 0.0;
  double rate_hz = 0.0;          // measured: (count - 1) / duration
  double nominal_rate_hz = 0.0;  // from run.yaml (0 when unknown)
  // Gaps longer than twice the nominal period: (start stamp, length in seconds).
  std::vector<std::pair<double, double>> gaps;
};

struct RunSummary {
  std::string name;
  double duration_s = 0.0;
  std::vector<StreamSummary> streams;
  double groundtruth_path_length_m = 0.0;
  size_t landmark_count = 0;
};

RunSummary SummarizeRun(const RunReader& run);
std::string FormatRunSummary(const RunReader& run, const RunSummary& summary);

}  // namespace tofslam
