// slam_offline's job, callable from every app (slam_benchmark runs it once per run and mode):
// read a run, feed its events through the SlamPipeline, write trajectory, keyframes, map exports,
// PNG renderings and report.json into an output folder -- every file atomically, and none at all
// when the run turns out to be invalid halfway.
#pragma once

#include <atomic>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "apps/pipeline/pipeline_config.h"
#include "sensors/io/run_reader.h"
#include "sensors/io/tum_io.h"
#include "sensors/measurements.h"

namespace tofslam::pipeline {

struct OfflineOptions {
  std::string run_dir;
  std::string out_dir = "out";
  std::string mode;                    // overrides the config's mode when not empty
  std::string config_path;             // optional YAML (pipeline_config.h)
  std::vector<std::string> overrides;  // --set key.path=value, applied after the file
  bool final_batch = false;
  RunOpenOptions open;
  bool progress = true;  // progress line on stderr
  std::string progress_label = "slam_offline";
  bool build_map = true;  // false: no voxel map (benchmarks)
  bool write_map_files = true;
  bool write_pngs = true;
  std::string rosbag_out;  // also write the estimate and the map as a ROS bag (rviz) here
  // 2: depth decoding and ICP clouds on worker threads ahead of the pipeline (DepthPrefetcher),
  // keyframe completion and the backend on threads of their own (SlamPipeline::
  // RunKeyframesOnThreads), the map pictures beside the map files; results identical to 1.
  int threads = 1;
  // Polled once per event and between output files; when set (SIGINT / SIGTERM) RunOffline
  // throws Interrupted (apps/pipeline/output_set.h) and leaves the output folder as it was.
  const std::atomic<bool>* stop = nullptr;
};

struct OfflineResult {
  nlohmann::json report;
  std::vector<StampedPose> trajectory;
  std::vector<StampedPose> groundtruth;
};

// Throws InputError / std::runtime_error with a clear message on bad input or unwritable output.
OfflineResult RunOffline(const OfflineOptions& options);

}  // namespace tofslam::pipeline
