// slam_offline RUN [--mode window|kf|odometry|icp] [--config FILE] [--set KEY=VALUE]... [--out DIR]
//              [--final-batch]
// Runs the SLAM pipeline on a logged run and writes trajectory, keyframes, map and report.
#include <CLI/CLI.hpp>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <iostream>

#include "apps/pipeline/allocator_policy.h"
#include "apps/pipeline/offline_runner.h"
#include "apps/pipeline/output_set.h"

namespace {
std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop.store(true); }

void AddOptions(CLI::App& app, tofslam::pipeline::OfflineOptions* o, double* fx) {
  app.add_option("RUN", o->run_dir, "run directory (or TUM / imported 7-Scenes folder)")
      ->required();
  app.add_option("--mode", o->mode, "estimator: window (default), kf, odometry, icp")
      ->check(CLI::IsMember({"window", "kf", "odometry", "icp"}));
  app.add_option("--config", o->config_path, "pipeline configuration YAML")
      ->check(CLI::ExistingFile);
  app.add_option("--set", o->overrides,
                 "KEY.PATH=VALUE: one config field, as in the YAML (e.g. icp.max_iterations=20)");
  app.add_option("--out", o->out_dir, "output directory")->capture_default_str();
  app.add_flag("--final-batch", o->final_batch,
               "re-optimize every keyframe in one batch at the end and map from those poses");
  app.add_flag("!--no-progress", o->progress, "no progress line on stderr");
  app.add_option("--rosbag-out", o->rosbag_out,
                 "also write the estimate (Path, Odometry, /tf) and the map (PointCloud2, "
                 "MarkerArray) as a ROS bag");
  app.add_flag("!--no-map", o->build_map,
               "do not build the voxel map (trajectory and report only)");
  app.add_option("--threads", o->threads,
                 "2: depth decoding and ICP clouds on two worker threads, keyframe completion "
                 "(colour, tags, map cloud) and the backend (estimator, loop closing) on one "
                 "thread each, beside the tracking thread (same results as 1)")
      ->check(CLI::Range(1, 2))
      ->capture_default_str();
  app.add_option("--fx", *fx, "focal length (px) for TUM folders without run.yaml");
}

void PrintSummary(const tofslam::pipeline::OfflineOptions& o,
                  const tofslam::pipeline::OfflineResult& r) {
  const auto& rep = r.report;
  std::printf(
      "frames %lld  keyframes %lld  real-time factor %.1fx (%.1fx with writing the outputs)  "
      "peak memory %.0f MB\n",
      static_cast<long long>(rep["frames"].get<int64_t>()),
      static_cast<long long>(rep["keyframes"].get<int64_t>()), rep["realtime_factor"].get<double>(),
      rep.value("realtime_factor_with_outputs", 0.0), rep["peak_rss_mb"].get<double>());
  if (!rep["ate_rmse_m"].is_null()) {
    std::printf("ate_rmse_m %.4f\n", rep["ate_rmse_m"].get<double>());
  }
  std::string files;
  for (const auto& f : rep["output_files"]) files += " " + f.get<std::string>();
  std::printf("outputs in %s:%s\n", o.out_dir.c_str(), files.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  tofslam::pipeline::KeepFreedMemoryForReuse();
  CLI::App app{
      "tofslam on a logged run: trajectory.tum, keyframes.tum, map.{bt,ot,ply}, "
      "map_top.png, map_side.png, report.json"};
  tofslam::pipeline::OfflineOptions o;
  double fx = 0;
  AddOptions(app, &o, &fx);
  CLI11_PARSE(app, argc, argv);
  if (fx > 0) {
    tofslam::CameraIntrinsics k = tofslam::CameraIntrinsics::KinectDefault();
    k.fx_px = k.fy_px = fx;
    o.open.intrinsics = k;
  }
  // SIGINT / SIGTERM stop at the next event or output file; the staged outputs are removed and
  // --out keeps its earlier complete set (or nothing).
  struct sigaction sa {};
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  o.stop = &g_stop;
  try {
    PrintSummary(o, tofslam::pipeline::RunOffline(o));
    return 0;
  } catch (const tofslam::pipeline::Interrupted& e) {
    std::cerr << "\nslam_offline: " << e.what() << "\n";
    return 130;
  } catch (const std::exception& e) {
    std::cerr << "\nslam_offline: " << e.what() << "\n";
    return 1;
  }
}
