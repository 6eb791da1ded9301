// slam_live's runtime: one acquisition thread per source -> a bounded input queue ordered by
// sensor stamps -> the pipeline (frontend + estimator) on the calling thread -> a mapping thread.
// When processing falls behind, depth frames (never encoder samples) are dropped and counted, so
// memory stays bounded however long the run. SIGINT/SIGTERM (via `stop`) drains the queues,
// finalizes the window and writes the same outputs as slam_offline plus live_stats.json.
#pragma once

#include <atomic>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sensors/calibration.h"
#include "sensors/io/tum_io.h"
#include "sensors/landmark_map.h"
#include "sensors/live/source.h"

namespace tofslam::view {
class ViewHub;
}

namespace tofslam::pipeline {

struct LiveOptions {
  std::vector<std::unique_ptr<Source>> sources;  // already opened
  RunConfig run_config;                          // calibration of the sensors
  std::optional<LandmarkMap> landmarks;
  std::vector<StampedPose> groundtruth;     // for the report, when known (replay)
  std::optional<double> first_depth_stamp;  // replay: where the initial pose is taken
  std::string run_name = "live";
  std::string out_dir = "out_live";
  std::string config_path;             // pipeline YAML
  std::vector<std::string> overrides;  // --set key.path=value, applied after the file
  std::string mode;                    // overrides the config's mode
  size_t depth_queue_capacity = 4;  // depth frames waiting for the pipeline; older ones are dropped
  size_t color_queue_capacity = 4;
  size_t map_queue_capacity = 8;  // keyframe clouds waiting for the mapping thread
  double snapshot_every_s = 0.0;  // map snapshots (wall seconds); 0: only at the end
  bool poses_to_stdout = false;   // TUM lines of the current pose
  std::string pose_udp;           // "HOST:PORT" (loopback or the operator's machine)
  std::string record_dir;         // write everything received as a run directory
  bool status_line = true;        // status on stderr every second
  double reorder_wait_s = 0.05;   // how long an event waits for earlier ones of other sources
  view::ViewHub* view = nullptr;  // --serve: the browser view, fed map changes, poses, images
};

// Returns the exit status. `stop` is polled; set it from a signal handler to shut down cleanly.
int RunLive(LiveOptions options, std::atomic<bool>* stop);

}  // namespace tofslam::pipeline
