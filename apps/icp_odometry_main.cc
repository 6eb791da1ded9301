// icp_odometry RUN --out TRAJ.tum: ToF/depth-only odometry (frontend/icp_odometry.h) over a run.
// One camera pose per depth frame; the first pose is the run's ground-truth camera pose at the
// first depth stamp when there is ground truth, else identity.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <iostream>

#include "frontend/icp_odometry.h"
#include "sensors/input_error.h"
#include "sensors/interrupt_cleanup.h"
#include "sensors/io/run_reader.h"
#include "sensors/io/tum_io.h"

namespace {

struct Options {
  std::string run_dir, out;
  std::string mode = "keyframe";
  std::string association = "projective";
  int decimation = 0;
  int budget = -1;
  double kf_m = -1, kf_rad = -1;
  int normal_window = -1;
  bool local_planes = false;
  bool line_of_sight_normals = false;
  int max_frames = 0;  // 0: every depth frame
};

int Run(const Options& o) {
  using namespace tofslam;
  const RunReader run = RunReader::Open(o.run_dir);
  if (run.depth().empty()) throw std::runtime_error(o.run_dir + ": the run has no depth frames");
  frontend::IcpOdometryConfig cfg;
  if (o.mode == "frame")
    cfg.mode = frontend::IcpOdometryMode::kFrameToFrame;
  else if (o.mode != "keyframe")
    throw std::runtime_error("--mode must be keyframe or frame");
  if (o.association == "kdtree")
    cfg.icp.association = frontend::IcpAssociation::kKdTree;
  else if (o.association != "projective")
    throw std::runtime_error("--association must be projective or kdtree");
  cfg.cloud.decimation = o.decimation;
  if (o.budget > 0) cfg.icp.selection.budget = o.budget;
  if (o.kf_m >= 0) cfg.keyframe_max_translation_m = o.kf_m;
  if (o.kf_rad >= 0) cfg.keyframe_max_rotation_rad = o.kf_rad;
  if (o.normal_window >= 0) cfg.cloud.normal_window_px = o.normal_window;
  if (o.local_planes) cfg.cloud.project_to_local_plane = true;
  if (o.line_of_sight_normals) cfg.cloud.line_of_sight_normals = true;
  const std::string err = cfg.Validate();
  if (!err.empty()) throw std::runtime_error("invalid configuration: " + err);

  const std::optional<Eigen::Isometry3d> T_world_cam0 =
      GroundTruthCameraAt(run, run.depth().front().stamp);
  const bool has_gt = T_world_cam0.has_value();
  frontend::IcpOdometry odo(cfg, run.config().tof,
                            T_world_cam0.value_or(Eigen::Isometry3d::Identity()));
  const size_t frames =
      o.max_frames > 0 ? std::min<size_t>(run.depth().size(), o.max_frames) : run.depth().size();
  std::vector<StampedPose> traj;
  traj.reserve(frames);
  int failed = 0, keyframes = 0;
  const auto start = std::chrono::steady_clock::now();
  for (size_t i = 0; i < frames; ++i) {
    const DepthFrame frame = run.LoadDepthFrame(i);
    const frontend::IcpOdometryFrame r = odo.Process(frame);
    if (i > 0 && !r.registered) ++failed;
    keyframes += r.new_keyframe;
    traj.push_back({run.depth()[i].stamp, r.T_world_cam});
    if (i % 50 == 0 || i + 1 == frames) {
      const double s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      std::fprintf(stderr, "\ricp_odometry: frame %zu/%zu  %.1f frames/s  failed %d  keyframes %d",
                   i + 1, frames, (i + 1) / std::max(s, 1e-9), failed, keyframes);
    }
  }
  const double secs =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::fprintf(stderr, "\n");
  WriteTumFile(o.out, traj, "icp_odometry " + o.run_dir + " (camera poses, mode " + o.mode + ")");
  std::printf(
      "frames %zu  time %.2f s  %.1f frames/s  registration failures %d  keyframes %d  decimation "
      "%d  start %s\n",
      traj.size(), secs, traj.size() / std::max(secs, 1e-9), failed, keyframes,
      odo.grid_decimation(), has_gt ? "ground truth" : "identity");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  tofslam::InstallInterruptCleanup();  // no orphan temporary files on SIGINT / SIGTERM
  CLI::App app{"ICP odometry over a run's depth frames; writes the camera trajectory (TUM)"};
  Options o;
  app.add_option("RUN", o.run_dir, "run directory")->required();
  app.add_option("--out", o.out, "output trajectory (TUM)")->required();
  app.add_option("--mode", o.mode,
                 "keyframe (register against the last keyframe) or frame (previous frame)");
  app.add_option("--association", o.association, "projective or kdtree");
  app.add_option("--decimation", o.decimation,
                 "block decimation of the depth image (0: auto, grid <= 160 px wide)");
  app.add_option("--budget", o.budget, "source points per registration (normal-space sampling)");
  app.add_option("--keyframe-m", o.kf_m, "new keyframe after this much translation (m)");
  app.add_option("--keyframe-rad", o.kf_rad, "new keyframe after this much rotation (rad)");
  app.add_option("--normal-window", o.normal_window,
                 "plane-fit normal window radius on the grid (px; 0: cross product)");
  app.add_flag(
      "--local-planes", o.local_planes,
      "move the points onto their local planes (DepthToCloudConfig::project_to_local_plane; "
      "on by default in slam_offline, off here: see IcpOdometryConfig)");
  app.add_flag("--line-of-sight-normals", o.line_of_sight_normals,
               "plane-fit normals corrected for range noise along the rays "
               "(DepthToCloudConfig::line_of_sight_normals)");
  app.add_option("--max-frames", o.max_frames, "only the first N depth frames (0: all)")
      ->check(CLI::NonNegativeNumber);
  CLI11_PARSE(app, argc, argv);
  try {
    return Run(o);
  } catch (const std::exception& e) {
    std::cerr << "icp_odometry: " << e.what() << "\n";
    return 1;
  }
}
