// Signed ICP bias per step along one stretch of the simulated corridor: pairs of 64x48 ToF frames
// 0.25 s apart (0.2 m, a keyframe step), rendered with independent noise per seed, registered
// with the frontend's tracking ICP from the true motion (or one off along the track by --guess-mm,
// as the wheels are). Prints the mean and spread of the yaw error and of the error along the
// wall's normal, and of the step along the path, for the tracking config and for each variant
// asked for: a bias of the same sign on every step is what turns into heading drift (or a scale
// error) over a loop, and the spread alone cannot show it.
//   build/bin/icp_bias_bench [--from S --to S] [--step S] [--seeds N] [--guess-mm MM] [--no-noise]
//                            [--set FIELD=VALUE]...   (frontend config fields, as slam_offline)
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>

#include "apps/pipeline/pipeline_config.h"
#include "frontend/depth_to_cloud.h"
#include "frontend/icp_registration.h"
#include "frontend/keyframe_frontend.h"
#include "sensors/sim/scenario.h"
#include "sensors/sim/simulator.h"
#include "sensors/sim/tof_renderer.h"
#include "sensors/sim/trajectory.h"

namespace {

using namespace tofslam;

struct Options {
  double from_s = 29.8, to_s = 36.0;  // the east wall's flat stretch (y 12..18)
  double step_s = 0.25;
  int seeds = 10;
  double guess_mm = 0.0;  // along the base's forward axis, like a wheel-scale error
  bool noise = true;
  std::vector<std::string> sets;
};

struct Stats {
  int n = 0, failed = 0;
  double yaw = 0, yaw2 = 0, normal = 0, along = 0, along2 = 0;  // deg, deg^2, m, m, m^2
};

// The tracking ICP of the pipeline config with the --set overrides, its footprint window resolved
// as the frontend does for 64x48 frames against 64x48 keyframes.
frontend::KeyframeFrontendConfig FrontendConfig(const std::vector<std::string>& sets) {
  pipeline::PipelineConfig c;
  for (const std::string& s : sets) pipeline::ApplyPipelineOverride(s, &c);
  frontend::KeyframeFrontendConfig f = c;
  if (f.icp_window_from_footprint) f.icp.projective_window_px = frontend::FootprintWindowPx(1, 1);
  return f;
}

Stats Measure(const Options& o, const frontend::KeyframeFrontendConfig& fc) {
  sim::Scenario sc = sim::LoadScenario(sim::ResolveScenarioPath("corridor_loop"));
  sc.tof_sim.noise = o.noise;
  const sim::Scene scene = sim::PrepareScene(sc, {}, 1, 0, 0);
  const sim::Trajectory path = sim::Trajectory::Build(sc.path);
  const sim::TofRenderer renderer(sc.tof, sc.tof_sim);
  const frontend::IcpRegistration icp(fc.icp);
  const CameraIntrinsics grid = frontend::DecimatedIntrinsics(sc.tof.intrinsics, 1);
  const Eigen::Isometry3d guess_error(Eigen::Translation3d(o.guess_mm / 1000.0, 0, 0));
  Stats st;
  for (int seed = 1; seed <= o.seeds; ++seed) {
    int k = 0;
    for (double t = o.from_s; t + o.step_s <= o.to_s; t += 0.1, k += 2) {
      const Eigen::Isometry3d T_world_a = path.T_world_base(t) * sc.T_base_cam;
      const Eigen::Isometry3d T_world_b = path.T_world_base(t + o.step_s) * sc.T_base_cam;
      const auto cloud = [&](const Eigen::Isometry3d& T, double stamp, int index) {
        return frontend::DepthToCloud(
            renderer.Render(scene.quads, scene.materials, T, stamp, seed, index), sc.tof,
            fc.icp_cloud);
      };
      const frontend::IcpTarget target = icp.PrepareTarget(cloud(T_world_a, t, k), grid);
      const Eigen::Isometry3d truth = T_world_a.inverse() * T_world_b;
      const Eigen::Isometry3d guess = truth * sc.T_base_cam.inverse() * guess_error * sc.T_base_cam;
      const frontend::IcpResult r = icp.Align(cloud(T_world_b, t + o.step_s, k + 1), target, guess);
      if (!r.converged) {
        ++st.failed;
        continue;
      }
      // The error in the world frame: yaw about z, translation along the camera's optical axis
      // (the wall's normal: the camera looks at the wall).
      const Eigen::Isometry3d E =
          T_world_a * r.T_target_source * truth.inverse() * T_world_a.inverse();
      const Eigen::AngleAxisd aa(E.linear());
      const double yaw_deg = (aa.angle() * aa.axis()).z() * 180.0 / M_PI;
      st.yaw += yaw_deg;
      st.yaw2 += yaw_deg * yaw_deg;
      st.normal += E.translation().dot(T_world_a.linear().col(2));
      // The relative translation's error along the robot's path (not E's: that one carries the
      // yaw error times the distance from the world origin).
      const Eigen::Vector3d dp_world =
          T_world_a.linear() * (r.T_target_source.translation() - truth.translation());
      const double along = dp_world.dot(path.T_world_base(t).linear().col(0));
      st.along += along;
      st.along2 += along * along;
      ++st.n;
    }
  }
  return st;
}

// Standard deviation from a sum and a sum of squares over n samples.
double Spread(double sum, double sum2, int n) {
  const double mean = sum / std::max(1, n);
  return std::sqrt(std::max(0.0, sum2 / std::max(1, n) - mean * mean));
}

void Print(const std::string& name, const Stats& s) {
  const int n = std::max(1, s.n);
  const double sd = Spread(s.yaw, s.yaw2, s.n);
  std::printf(
      "%-40s pairs %4d failed %2d  yaw mean %+.4f deg (sem %.4f) sd %.4f  normal %+.2f mm"
      "  along %+.3f mm (sd %.3f)\n",
      name.c_str(), s.n, s.failed, s.yaw / n, sd / std::sqrt(n), sd, 1000.0 * s.normal / n,
      1000.0 * s.along / n, 1000.0 * Spread(s.along, s.along2, s.n));
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"signed ICP yaw bias per keyframe step on simulated corridor pairs"};
  app.add_option("--from", o.from_s, "first pair's stamp, s (default: the east wall's flat part)");
  app.add_option("--to", o.to_s, "last stamp, s");
  app.add_option("--step", o.step_s, "time between the pair's frames, s")
      ->check(CLI::PositiveNumber);
  app.add_option("--seeds", o.seeds, "noise seeds")->check(CLI::Range(1, 1000));
  app.add_option("--guess-mm", o.guess_mm, "guess error along the robot's forward axis, mm");
  bool no_noise = false;
  app.add_flag("--no-noise", no_noise, "exact ToF ranges (the geometry's own bias)");
  app.add_option("--set", o.sets, "a variant: FIELD=VALUE of the pipeline config (repeatable)");
  CLI11_PARSE(app, argc, argv);
  o.noise = !no_noise;
  try {
    Print("tracking ICP (default)", Measure(o, FrontendConfig({})));
    for (const std::string& s : o.sets) Print(s, Measure(o, FrontendConfig({s})));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "icp_bias_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
