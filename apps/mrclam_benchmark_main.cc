// mrclam_benchmark DIR --robot N: the real-data fusion benchmark on UTIAS MR.CLAM (real odometry,
// range-bearing sightings of known landmarks, Vicon ground truth). Runs dead reckoning, the Kalman
// filter and the sliding window on the same keyframes and noise models and prints, per mode,
// "MODE ate_rmse_m VALUE" (ATE after SE(3) alignment, apps/eval/trajectory_metrics.h), then extra
// figures (keyframes, factor/rejection counts, solve times). With --out DIR the same figures go to
// DIR/report.json ({"modes": {MODE: {...}}}) and each mode's trajectory to DIR/MODE.tum.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <exception>
#include <iostream>
#include <nlohmann/json.hpp>

#include "apps/eval/trajectory_metrics.h"
#include "backend/estimator.h"
#include "backend/estimator_config_io.h"
#include "backend/mrclam_dataset.h"
#include "sensors/atomic_file.h"
#include "sensors/geometry.h"
#include "sensors/interrupt_cleanup.h"
#include "sensors/io/tum_io.h"

namespace {

struct Args {
  std::string dir;
  int robot = 1;
  int window_size = 30;
  std::string config;
  std::string out_dir;  // report.json and MODE.tum; empty: stdout only
  tofslam::backend::MrclamNoise noise;
};

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// One estimator over every keyframe; its stats (solve time, factor and rejection counts) go to
// *stats_json, its keyframe poses are returned.
std::vector<tofslam::StampedPose> RunMode(const std::string& mode,
                                          const tofslam::backend::EstimatorOptions& options,
                                          const std::vector<tofslam::KeyframeMeasurements>& kfs,
                                          nlohmann::json* stats_json) {
  auto est = tofslam::backend::CreateEstimator(mode, options);
  for (size_t i = 0; i < kfs.size(); ++i) {
    est->AddKeyframe(kfs[i]);
    if (i % 200 == 0) std::cerr << "\r" << mode << " " << i << "/" << kfs.size() << std::flush;
  }
  est->Finish();
  std::cerr << "\r" << mode << " done            \n";
  const tofslam::backend::EstimatorStats stats = est->Stats();
  (*stats_json)["solve_ms_median"] = Median(stats.solve_ms);
  (*stats_json)["factors"] = nlohmann::json::object();
  (*stats_json)["rejections"] = nlohmann::json::object();
  for (const auto& [k, v] : stats.factors) (*stats_json)["factors"][k] = v;
  for (const auto& [k, v] : stats.rejections) (*stats_json)["rejections"][k] = v;
  const auto poses = est->Poses();
  std::vector<tofslam::StampedPose> traj;
  for (const auto& m : kfs) traj.push_back({m.stamp, poses.at(m.keyframe_id)});
  return traj;
}

int Run(const Args& a) {
  using namespace tofslam;
  const backend::MrclamData data = backend::LoadMrclam(a.dir, a.robot);
  const std::vector<KeyframeMeasurements> keyframes = backend::MrclamKeyframes(data, a.noise);
  std::cerr << "mrclam_benchmark: robot " << a.robot << ": " << keyframes.size() << " keyframes, "
            << data.sightings.size() << " landmark sightings (" << data.skipped_sightings
            << " of robots skipped)\n";
  backend::EstimatorOptions options;
  options.point_landmarks = data.landmarks;
  options.has_initial_pose = true;
  Eigen::Vector3d start;
  backend::MrclamTruthAt(data, keyframes.front().stamp, &start);
  options.T_world_base_initial = Se2ToSe3(start);
  options.window.window_size = a.window_size;
  options.window.planar_prior = true;
  if (!a.config.empty()) backend::LoadEstimatorConfig(a.config, &options);
  std::vector<StampedPose> gt;
  for (const auto& m : keyframes) {
    Eigen::Vector3d p;
    if (backend::MrclamTruthAt(data, m.stamp, &p)) gt.push_back({m.stamp, Se2ToSe3(p)});
  }
  std::printf("keyframes %zu\n", keyframes.size());
  nlohmann::json report = {
      {"robot", a.robot}, {"keyframes", keyframes.size()}, {"sightings", data.sightings.size()}};
  if (!a.out_dir.empty()) EnsureDirectory(a.out_dir);
  for (const std::string mode : {"odometry", "kf", "window"}) {
    const std::vector<StampedPose> traj = RunMode(mode, options, keyframes, &report["modes"][mode]);
    const eval::TrajectoryErrors err = eval::EvaluateTrajectory(gt, traj, {});
    nlohmann::json& r = report["modes"][mode];
    r["ate_rmse_m"] = err.ate_rmse_m;
    r["ate_max_m"] = err.ate_max_m;
    std::printf("%s ate_rmse_m %.4f\n%s ate_max_m %.4f\n%s solve_ms_median %.3f\n", mode.c_str(),
                err.ate_rmse_m, mode.c_str(), err.ate_max_m, mode.c_str(),
                r["solve_ms_median"].get<double>());
    for (const char* group : {"factors", "rejections"}) {
      for (const auto& [k, v] : r[group].items())
        std::printf("%s %s.%s %lld\n", mode.c_str(), group, k.c_str(), v.get<long long>());
    }
    if (!a.out_dir.empty()) WriteTumFile(a.out_dir + "/" + mode + ".tum", traj);
  }
  if (!a.out_dir.empty()) WriteFileAtomic(a.out_dir + "/report.json", report.dump(2) + "\n");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  tofslam::InstallInterruptCleanup();  // no orphan temporary files on SIGINT / SIGTERM
  CLI::App app{"Dead reckoning vs Kalman filter vs sliding window on UTIAS MR.CLAM"};
  Args a;
  app.add_option("dir", a.dir, "MR.CLAM dataset folder")->required()->check(CLI::ExistingDirectory);
  app.add_option("--robot", a.robot, "robot number (Robot{N}_*.dat)")->check(CLI::Range(1, 5));
  app.add_option("--window-size", a.window_size, "window keyframes")->check(CLI::Range(2, 1000));
  app.add_option("--out", a.out_dir, "write report.json and MODE.tum trajectories here");
  app.add_option("--config", a.config, "estimator YAML (backend/estimator_config_io.h)")
      ->check(CLI::ExistingFile);
  app.add_option("--sigma-range", a.noise.sigma_range_m, "range sigma, m");
  app.add_option("--sigma-bearing", a.noise.sigma_bearing_rad, "bearing sigma, rad");
  app.add_option("--alpha-forward", a.noise.alpha_forward, "odometry forward noise, m per m");
  app.add_option("--alpha-turn", a.noise.alpha_turn, "odometry turn noise, rad per rad");
  app.add_option("--rate-rad", a.noise.rate_rad, "odometry heading random walk, rad/sqrt(s)");
  app.add_option("--rate-m", a.noise.rate_m, "odometry position random walk, m/sqrt(s)");
  app.add_option("--keyframe-interval", a.noise.max_keyframe_interval_s,
                 "max seconds between keyframes");
  CLI11_PARSE(app, argc, argv);
  try {
    return Run(a);
  } catch (const std::exception& e) {
    std::cerr << "mrclam_benchmark: error: " << e.what() << "\n";
    return 1;
  }
}
