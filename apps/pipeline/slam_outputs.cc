#include "apps/pipeline/slam_outputs.h"

#include <sys/resource.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "map/map_render.h"
#include "sensors/atomic_file.h"
#include "sensors/trajectory_metrics.h"

namespace tofslam::pipeline {

namespace fs = std::filesystem;
using json = nlohmann::json;

double PeakRssMb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;  // ru_maxrss is in KiB on Linux
}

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
    if (m.has_odometry) mix_pose(m.odometry.T_a_b, m.odometry.information);
    if (m.has_icp) mix_pose(m.icp.T_a_b, m.icp.information);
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
  report["mode"] = config.mode;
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
                   {"accepted", pipeline.counters().icp_converged}};
  report["batch"] = in.batch;
  report["measurements_digest"] = MeasurementsDigest(pipeline.measurements());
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
                     {"colored_points", pipeline.counters().colored_points}};
  }
  report["peak_rss_mb"] = PeakRssMb();
  report["config"] = {{"mode", config.mode},
                      {"keyframe_min_translation_m", config.keyframes.min_translation_m},
                      {"keyframe_min_rotation_deg", config.keyframes.min_rotation_deg},
                      {"keyframe_max_interval_s", config.keyframes.max_interval_s},
                      {"use_odometry", config.use_odometry},
                      {"use_icp", config.use_icp},
                      {"use_landmarks", config.use_landmarks},
                      {"icp_information_scale", config.icp_information_scale},
                      {"icp_decimation", pipeline.icp_decimation()},
                      {"wheel_steering_offset_sigma_rad",
                       config.wheel_odometry.steering_offset_sigma_rad},
                      {"wheel_scale_sigma", config.wheel_odometry.scale_sigma},
                      {"wheel_differential_scale_sigma",
                       config.wheel_odometry.differential_scale_sigma},
                      {"window_size", config.estimator.window.window_size},
                      {"window_linear_solver", config.estimator.window.linear_solver},
                      {"window_tag_gate_chi2", config.estimator.window.tag_gate_chi2},
                      {"window_gate_reopen_after", config.estimator.window.gate_reopen_after},
                      {"kf_tag_gate_chi2", config.estimator.kf.tag_gate_chi2},
                      {"kf_icp_gate_chi2", config.estimator.kf.icp_gate_chi2},
                      {"kf_gate_reopen_after", config.estimator.kf.gate_reopen_after},
                      {"map_resolution_m", config.map.resolution_m},
                      {"initial_pose_from_groundtruth", config.initial_pose_from_groundtruth}};
  return report;
}

void WriteMapSnapshot(const std::string& out_dir, const map::ColorVoxelMap& map,
                      const std::vector<map::TrajectoryOverlay>& overlays,
                      const std::string& title) {
  const fs::path out(out_dir);
  map.WriteBt((out / "map.bt").string());
  map.WriteOt((out / "map.ot").string());
  map::RenderTopDownPng(map, overlays, title, (out / "map_top.png").string());
}

void WriteSlamOutputs(const std::string& out_dir, const SlamPipeline& pipeline,
                      const map::ColorVoxelMap* map, const std::vector<StampedPose>& gt,
                      const json& report, const OutputOptions& options) {
  const fs::path out(out_dir);
  const std::string mode = pipeline.config().mode;
  const std::vector<StampedPose> trajectory = pipeline.FrameTrajectory();
  WriteTumFile((out / "trajectory.tum").string(), trajectory, "tofslam " + mode + " trajectory");
  WriteTumFile((out / "keyframes.tum").string(), pipeline.KeyframeTrajectory(),
               "tofslam " + mode + " keyframes");
  if (map) {
    if (options.write_map_files) {
      map->WriteBt((out / "map.bt").string());
      map->WriteOt((out / "map.ot").string());
      map->WritePly((out / "map.ply").string());
    }
    if (options.write_pngs) {
      const std::vector<map::TrajectoryOverlay> overlays = Overlays(gt, trajectory, mode);
      const std::string title = pipeline.run_config().name + " - " + mode;
      map::RenderTopDownPng(*map, overlays, title, (out / "map_top.png").string());
      map::RenderSidePng(*map, overlays, title, (out / "map_side.png").string());
    }
  }
  WriteFileAtomic((out / "report.json").string(), report.dump(2) + "\n");
}

}  // namespace tofslam::pipeline
