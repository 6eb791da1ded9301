// What slam_offline and slam_live write: trajectory.tum, keyframes.tum, map.{bt,ot,ply},
// map_top.png, map_side.png and report.json -- each atomically (temporary name, then rename).
#pragma once

#include <atomic>
#include <chrono>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apps/pipeline/slam_pipeline.h"
#include "map/map_render.h"
#include "sensors/io/rosbag/rosbag_export.h"
#include "sensors/io/tum_io.h"
#include "sensors/stage_timer.h"

namespace tofslam::pipeline {

struct ReportInputs {
  std::string run;                          // where the data came from
  double duration_s = 0.0;                  // sensor time covered
  double wall_s = 0.0;                      // processing wall time
  std::vector<double> frame_ms;             // wall time per depth frame (load + process)
  const StageTimes* extra_times = nullptr;  // e.g. image loading
  const std::vector<StampedPose>* groundtruth = nullptr;
  nlohmann::json batch = nullptr;  // --final-batch summary
};

// report.json: per-stage times (median, p95), factor counts, rejections with reasons, ATE/RPE
// when there is ground truth, map statistics, peak memory, real-time factor, configuration.
nlohmann::json BuildReport(const SlamPipeline& pipeline, const map::ColorVoxelMap* map,
                           const ReportInputs& inputs);

struct OutputOptions {
  bool write_map_files = true;
  bool write_pngs = true;
  // More JSON files of the set (slam_live's live_stats.json), written with the others.
  std::map<std::string, nlohmann::json> extra_json;
  const std::atomic<bool>* stop = nullptr;  // set by SIGINT/SIGTERM: throws Interrupted
  int threads = 1;  // 2 or more: the map pictures render beside the map files and the grid
  // With duration_s > 0: report.json also gets wall_s_with_outputs (from `started` until every
  // file but report.json is written) and realtime_factor_with_outputs (duration_s over it).
  double duration_s = 0.0;
  std::chrono::steady_clock::time_point started{};
};

// Writes every output into out_dir as one all-or-nothing set (apps/pipeline/output_set.h):
// report.json comes last and lists the files; stale files of an earlier set are removed.
// Returns the report as written (with the grid's figures and "output_files").
nlohmann::json WriteSlamOutputs(const std::string& out_dir, const SlamPipeline& pipeline,
                                const map::ColorVoxelMap* map,
                                const std::vector<StampedPose>& groundtruth,
                                const nlohmann::json& report, const OutputOptions& options);

// Map snapshot for the operator: map.bt, map.ot and map_top.png.
void WriteMapSnapshot(const std::string& out_dir, const map::ColorVoxelMap& map,
                      const std::vector<map::TrajectoryOverlay>& overlays,
                      const std::string& title);

// The estimate (frames and keyframes) and the occupied voxels, for WriteRosbagExport.
RosbagExportInput RosbagExportOf(const SlamPipeline& pipeline);

std::string MeasurementsDigest(const std::vector<KeyframeMeasurements>& measurements);
double PeakRssMb();
// CPU time of the process so far (every thread, user + system), seconds.
double CpuSeconds();

}  // namespace tofslam::pipeline
