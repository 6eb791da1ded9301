#include "apps/pipeline/slam_outputs.h"

#include <sys/resource.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <future>

#include "apps/eval/trajectory_metrics.h"
#include "apps/pipeline/config_json.h"
#include "apps/pipeline/output_set.h"
#include "apps/pipeline/pipeline_config_fields.h"
#include "map/map_render.h"
#include "map/occupancy_grid_io.h"
#include "sensors/atomic_file.h"
#include "sensors/stage_timer.h"

namespace tofslam::pipeline {

namespace fs = std::filesystem;
using json = nlohmann::json;

double PeakRssMb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;  // ru_maxrss is in KiB on Linux
}

double CpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

namespace {

// The estimated wheel calibration offsets (the estimator, keyed by its name, the global graph and
// the frontend), in physical units: the estimate is in prior sigmas (sensors/measurements.h).
// null when nothing estimated them.
json OdometryCalibrationReport(const std::string& estimator, const std::vector<double>& offsets,
                               const std::vector<double>& graph,
                               const std::vector<double>& frontend,
                               const frontend::WheelOdometryConfig& w) {
  auto physical = [&](const std::vector<double>& c) -> json {
    if (c.size() != 3) return nullptr;
    return {{"steering_offset_deg", c[0] * w.steering_offset_sigma_rad * 180.0 / M_PI},
            {"wheel_radius_scale", 1.0 + c[1] * w.scale_sigma},
            {"right_left_radius_ratio", 1.0 + c[2] * w.differential_scale_sigma},
            {"in_prior_sigmas", c}};
  };
  if (offsets.empty() && graph.empty() && frontend.empty()) return nullptr;
  return {{estimator, physical(offsets)},
          {"global_graph", physical(graph)},
          {"frontend_icp_guess", physical(frontend)}};
}

}  // namespace

std::string MeasurementsDigest(const std::vector<KeyframeMeasurements>& measurements) {
  uint64_t h = 1469598103934665603ULL;  // FNV-1a
  auto mix = [&h](const void* data, size_t n) {
    const unsigned char* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < n; ++i) {
      h ^= p[i];
      h *= 1099511628211ULL;
    }
  };
  auto mix_pose = [&](const Eigen::Isometry3d& T, const Matrix6d& info) {
    mix(T.matrix().data(), sizeof(double) * 16);
    mix(info.data(), sizeof(double) * 36);
  };
  for (const KeyframeMeasurements& m : measurements) {
    mix(&m.keyframe_id, sizeof(m.keyframe_id));
    mix(&m.stamp, sizeof(m.stamp));
    if (m.odometry.has_value()) {
      mix_pose(m.odometry->T_a_b, m.odometry->information);
      mix(m.odometry->calibration_jacobian.data(), sizeof(double) * 18);
      mix(m.odometry->information_given_calibration.data(), sizeof(double) * 36);
    }
    if (m.icp.has_value()) mix_pose(m.icp->T_a_b, m.icp->information);
    for (const LandmarkObservation& o : m.landmarks) {
      mix(&o.tag_id, sizeof(o.tag_id));
      mix_pose(o.T_cam_tag, o.information);
    }
  }
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

namespace {

json Number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

std::vector<map::TrajectoryOverlay> Overlays(const std::vector<StampedPose>& gt,
                                             const std::vector<StampedPose>& est,
                                             const std::string& mode) {
  auto overlay = [](const std::string& name, std::array<uint8_t, 3> rgb,
                    const std::vector<StampedPose>& poses) {
    map::TrajectoryOverlay o;
    o.name = name;
    o.rgb = rgb;
    for (const StampedPose& p : poses) o.positions_m.push_back(p.pose.translation());
    return o;
  };
  std::vector<map::TrajectoryOverlay> out;
  if (!gt.empty()) out.push_back(overlay("ground truth", {30, 30, 30}, gt));
  out.push_back(overlay("estimate (" + mode + ")", {230, 30, 30}, est));
  return out;
}

}  // namespace

json BuildReport(const SlamPipeline& pipeline, const map::ColorVoxelMap* map,
                 const ReportInputs& in) {
  const PipelineConfig& config = pipeline.config();
  json report;
  report["run"] = in.run;
  report["mode"] = backend::EstimatorModeName(config.mode);
  report["final_batch"] = config.final_batch;
  report["frames"] = pipeline.counters().depth_frames;
  report["keyframes"] = pipeline.counters().keyframes;
  report["duration_s"] = in.duration_s;
  report["wall_s"] = in.wall_s;
  report["realtime_factor"] = in.wall_s > 0 ? in.duration_s / in.wall_s : 0.0;
  report["frame_ms_median"] = StageTimes::Percentile(in.frame_ms, 0.5);
  report["frame_ms_p95"] = StageTimes::Percentile(in.frame_ms, 0.95);
  json stages = json::object();
  auto add_stages = [&](const StageTimes& t) {
    for (const auto& [name, v] : t.samples()) {
      double total = 0;
      for (double x : v) total += x;
      stages[name] = {{"median_ms", StageTimes::Percentile(v, 0.5)},
                      {"p95_ms", StageTimes::Percentile(v, 0.95)},
                      {"count", v.size()},
                      {"total_ms", total}};
    }
  };
  add_stages(pipeline.times());
  if (in.extra_times) add_stages(*in.extra_times);
  report["stages"] = stages;
  const backend::EstimatorStats es = pipeline.estimator().Stats();
  report["factors"] = es.factors;
  json rejections = es.rejections;
  for (const auto& [k, v] : pipeline.counters().rejections) rejections["frontend_" + k] = v;
  report["rejections"] = rejections;
  report["landmarks"] = pipeline.landmark_report();
  report["solve_ms_median"] = StageTimes::Percentile(es.solve_ms, 0.5);
  report["solve_ms_p95"] = StageTimes::Percentile(es.solve_ms, 0.95);
  report["icp"] = {{"runs", pipeline.counters().icp_runs},
                   {"accepted", pipeline.counters().icp_converged},
                   {"keyframes_refined", pipeline.counters().icp_refined},
                   {"keyframe_refinements_rejected", pipeline.counters().icp_refine_rejected}};
  report["odometry_calibration"] = OdometryCalibrationReport(
      pipeline.estimator().Name(), es.odometry_calibration,
      pipeline.loop_closing() ? pipeline.loop_closing()->OdometryCalibration()
                              : std::vector<double>{},
      pipeline.FrontendOdometryCalibration(), config.wheel_odometry);
  report["batch"] = in.batch;
  report["measurements_digest"] = MeasurementsDigest(pipeline.measurements());
  report["loop_closure"] = pipeline.loop_closing() ? pipeline.loop_closing()->Report(
                                                         in.groundtruth, pipeline.T_base_gtframe())
                                                   : nullptr;
  report["ate_rmse_m"] = nullptr;
  if (in.groundtruth && !in.groundtruth->empty()) {
    const eval::TrajectoryErrors err =
        eval::EvaluateTrajectory(*in.groundtruth, pipeline.FrameTrajectory(), {});
    report["ate_rmse_m"] = Number(err.ate_rmse_m);
    report["ate_max_m"] = Number(err.ate_max_m);
    report["rpe_trans_rmse_m"] = Number(err.rpe_trans_rmse_m);
    report["rpe_rot_rmse_deg"] = Number(err.rpe_rot_rmse_deg);
    report["rpe_trans_m_per_m"] = Number(err.rpe_trans_m_per_m);
    report["rpe_rot_deg_per_m"] = Number(err.rpe_rot_deg_per_m);
    report["eval_pairs"] = err.pairs;
  }
  if (map) {
    const map::MapStats st = map->Stats();
    report["map"] = {{"resolution_m", map->config().resolution_m},
                     {"occupied_voxels", st.occupied_voxels},
                     {"free_voxels", st.free_voxels},
                     {"known_voxels", st.known_voxels},
                     {"volume_m3", st.volume_m3},
                     {"memory_mb", st.memory_bytes / 1e6},
                     {"insertions", pipeline.map_insertions()},
                     {"stored_keyframe_clouds", pipeline.peak_stored_clouds()},
                     {"stored_keyframe_clouds_mb", pipeline.peak_stored_cloud_bytes() / 1e6},
                     {"colored_points", pipeline.counters().colored_points}};
  }
  report["peak_rss_mb"] = PeakRssMb();
  report["cpu_s"] = CpuSeconds();  // every thread, user + system
  // Every field, under the keys of --config (the block reads back as a config file).
  report["config"] = ConfigToJson(config);
  report["icp_decimation"] = pipeline.icp_decimation();
  return report;
}

RosbagExportInput RosbagExportOf(const SlamPipeline& pipeline) {
  RosbagExportInput in;
  in.frames = pipeline.FrameTrajectory();
  in.keyframes = pipeline.KeyframeTrajectory();
  if (pipeline.run_config().groundtruth_frame == GroundTruthFrame::kCamera)
    in.base_frame = "camera";
  if (const map::ColorVoxelMap* map = pipeline.voxel_map()) {
    in.voxel_size_m = map->config().resolution_m;
    for (const map::OccupiedVoxel& v : map->OccupiedVoxels())
      in.voxels.push_back({v.center_m, v.rgb});
  }
  return in;
}

void WriteMapSnapshot(const std::string& out_dir, const map::ColorVoxelMap& map,
                      const std::vector<map::TrajectoryOverlay>& overlays,
                      const std::string& title) {
  const fs::path out(out_dir);
  map.WriteBt((out / "map.bt").string());
  map.WriteOt((out / "map.ot").string());
  map::RenderTopDownPng(map, overlays, title, (out / "map_top.png").string());
}

namespace {

// map_grid.{pgm,yaml} (ROS map_server) and map_grid.png; returns the grid's figures for the report.
json WriteGrid(const map::ColorVoxelMap& map, const map::OccupancyGridConfig& config,
               const std::vector<map::TrajectoryOverlay>& overlays, const std::string& title,
               bool write_png, OutputSet* set) {
  const map::OccupancyGrid grid = map::BuildOccupancyGrid(map, config);
  map::WriteMapServerGrid(grid, set->Path("map_grid.pgm"), set->Path("map_grid.yaml"));
  if (write_png)
    map::RenderOccupancyGridPng(grid, overlays, title + " - 2D grid", set->Path("map_grid.png"));
  return {{"resolution_m", grid.resolution_m},
          {"width_cells", grid.width},
          {"height_cells", grid.height},
          {"origin_m", {grid.origin_m.x(), grid.origin_m.y()}},
          {"occupied_cells", grid.Count(map::OccupancyGrid::kOccupied)},
          {"free_cells", grid.Count(map::OccupancyGrid::kFree)}};
}

// report["stages"][stage] for a group of files written once.
void RecordStage(json* report, const char* stage, double ms) {
  (*report)["stages"][stage] = {{"median_ms", ms}, {"p95_ms", ms}, {"count", 1}, {"total_ms", ms}};
}

// The map's files, pictures and grid. WriteOt refreshes the tree's inner-node colours; after it
// every writer only reads the map, so with threads >= 2 the pictures render on a second thread
// beside the files.
void WriteMapOutputs(const map::ColorVoxelMap& map, const SlamPipeline& pipeline,
                     const std::vector<map::TrajectoryOverlay>& overlays, const std::string& title,
                     const OutputOptions& options, OutputSet* set, json* report) {
  ScopedStage files(nullptr, "");
  if (options.write_map_files) map.WriteOt(set->Path("map.ot"));
  std::future<double> pngs;
  if (options.write_pngs) {
    auto render = [&map, &overlays, &title, top = set->Path("map_top.png"),
                   side = set->Path("map_side.png")] {
      ScopedStage s(nullptr, "");
      map::RenderTopDownPng(map, overlays, title, top);
      map::RenderSidePng(map, overlays, title, side);
      return s.ElapsedMs();
    };
    pngs = std::async(options.threads >= 2 ? std::launch::async : std::launch::deferred,
                      std::move(render));
  }
  if (options.write_map_files) {
    map.WriteBt(set->Path("map.bt"));
    map.WritePly(set->Path("map.ply"));
    RecordStage(report, "write_map_files", files.ElapsedMs());
    if (pipeline.config().grid.enabled) {
      ScopedStage s(nullptr, "");
      (*report)["grid"] =
          WriteGrid(map, pipeline.config().grid, overlays, title, options.write_pngs, set);
      RecordStage(report, "write_grid", s.ElapsedMs());
    }
  }
  if (pngs.valid()) RecordStage(report, "write_map_pngs", pngs.get());
}

}  // namespace

json WriteSlamOutputs(const std::string& out_dir, const SlamPipeline& pipeline,
                      const map::ColorVoxelMap* map, const std::vector<StampedPose>& gt,
                      const json& report, const OutputOptions& options) {
  OutputSet set(out_dir, options.stop);
  const std::string mode = backend::EstimatorModeName(pipeline.config().mode);
  json full_report = report;
  // Writing is timed too (stages write_*), each group once, by the thread that writes it.
  const std::vector<StampedPose> trajectory = pipeline.FrameTrajectory();
  {
    ScopedStage s(nullptr, "");
    WriteTumFile(set.Path("trajectory.tum"), trajectory, "tofslam " + mode + " trajectory");
    WriteTumFile(set.Path("keyframes.tum"), pipeline.KeyframeTrajectory(),
                 "tofslam " + mode + " keyframes");
    RecordStage(&full_report, "write_trajectories", s.ElapsedMs());
  }
  if (map) {
    WriteMapOutputs(*map, pipeline, Overlays(gt, trajectory, mode),
                    pipeline.run_config().name + " - " + mode, options, &set, &full_report);
  }
  for (const auto& [name, content] : options.extra_json) {
    WriteFileAtomic(set.Path(name), content.dump(2) + "\n");
  }
  if (options.duration_s > 0) {
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - options.started).count();
    full_report["wall_s_with_outputs"] = wall;
    full_report["realtime_factor_with_outputs"] = wall > 0 ? options.duration_s / wall : 0.0;
  }
  return set.Commit(full_report);
}

}  // namespace tofslam::pipeline
