// Robot motion of the simulator: the corridor loop closes around a ~25 x 20 m box, and
// integrating the encoder ticks with the TRUE wheel parameters reproduces the ground truth within
// 1 mm per metre (for Ackermann and differential drive), while the nominal parameters do not.
#include <gtest/gtest.h>

#include <cmath>

#include "sensors/geometry.h"
#include "sensors/sim/scenario.h"
#include "sensors/sim/trajectory.h"
#include "sensors/sim/wheel_sim.h"

namespace tofslam::sim {
namespace {

std::string ScenarioFile(const std::string& name) {
  return std::string(TOFSLAM_DATASETS) + "/scenarios/" + name + ".yaml";
}

TEST(SimMotion, CorridorLoopClosesAroundTheBox) {
  const Scenario sc = LoadScenario(ScenarioFile("corridor_loop"));
  const Trajectory tr = Trajectory::Build(sc.path);
  const Eigen::Isometry3d start = tr.T_world_base(0.0);
  const Eigen::Isometry3d end = tr.T_world_base(tr.duration_s());
  EXPECT_LT((start.translation() - end.translation()).norm(), 0.5);
  EXPECT_LT(std::abs(WrapAngle(YawOf(start) - YawOf(end))), 0.01);
  double xmin = 1e9, xmax = -1e9, ymin = 1e9, ymax = -1e9;
  for (double t = 0; t <= tr.duration_s(); t += 0.1) {
    const Eigen::Vector3d p = tr.T_world_base(t).translation();
    xmin = std::min(xmin, p.x());
    xmax = std::max(xmax, p.x());
    ymin = std::min(ymin, p.y());
    ymax = std::max(ymax, p.y());
  }
  // The centre line of a 2 m wide corridor inside a 25 x 20 m outline.
  EXPECT_NEAR(xmax - xmin, 23.0, 0.1);
  EXPECT_NEAR(ymax - ymin, 18.0, 0.1);
  EXPECT_GT(xmin, 0.5);
  EXPECT_LT(xmax, 24.5);
  EXPECT_GT(tr.length_m(), 75.0);
  EXPECT_NEAR(sc.path.speed_mps, 0.8, 1e-9);
}

TEST(SimMotion, HeadingIsContinuousAndSpeedBounded) {
  const Scenario sc = LoadScenario(ScenarioFile("corridor_loop"));
  const Trajectory tr = Trajectory::Build(sc.path);
  Eigen::Isometry3d prev = tr.T_world_base(0.0);
  for (double t = 0.01; t <= tr.duration_s(); t += 0.01) {
    const Eigen::Isometry3d T = tr.T_world_base(t);
    const double step = (T.translation() - prev.translation()).norm();
    EXPECT_LE(step, 0.8 * 0.01 + 1e-9);
    EXPECT_LT(std::abs(WrapAngle(YawOf(T) - YawOf(prev))), 0.8 * 0.01 / 1.0 + 1e-6);
    prev = T;
  }
}

struct Pose2 {
  double x = 0, y = 0, yaw = 0;
};

// Exact rear-axle integration of cumulative encoder ticks: each step is an arc of length
// (dl + dr) / 2 turning by (dr - dl) / b.
std::vector<Pose2> Integrate(const std::vector<EncoderSample>& e, const WheelParameters& w,
                             Pose2 start) {
  std::vector<Pose2> out{start};
  Pose2 p = start;
  for (size_t i = 1; i < e.size(); ++i) {
    const double dl = (e[i].left_ticks - e[i - 1].left_ticks) * w.MetresPerTickLeft();
    const double dr = (e[i].right_ticks - e[i - 1].right_ticks) * w.MetresPerTickRight();
    const double ds = 0.5 * (dl + dr), dth = (dr - dl) / w.track_width_m;
    const double chord = std::abs(dth) < 1e-12 ? ds : 2.0 * ds / dth * std::sin(0.5 * dth);
    p.x += chord * std::cos(p.yaw + 0.5 * dth);
    p.y += chord * std::sin(p.yaw + 0.5 * dth);
    p.yaw += dth;
    out.push_back(p);
  }
  return out;
}

void CheckIntegration(const std::string& scenario, double duration) {
  Scenario sc = LoadScenario(ScenarioFile(scenario));
  const Trajectory tr = Trajectory::Build(sc.path);
  WheelSimConfig cfg = sc.wheels;
  cfg.noise = false;  // no per-sample slip: only the systematic (true vs nominal) differences
  cfg.steering_bias_rad = 0.0;
  const std::vector<EncoderSample> enc = SimulateEncoders(tr, cfg, duration, 5);
  ASSERT_GT(enc.size(), 100u);
  const Eigen::Vector3d s0 = Se3ToSe2(tr.T_world_base(0));
  const std::vector<Pose2> truth_int = Integrate(enc, cfg.truth, {s0.x(), s0.y(), s0.z()});
  const std::vector<Pose2> nominal_int =
      Integrate(enc, sc.wheels_nominal, {s0.x(), s0.y(), s0.z()});
  double max_ratio = 0.0, nominal_end = 0.0;
  for (size_t i = 0; i < enc.size(); ++i) {
    const double travelled = tr.ArcLengthAt(enc[i].stamp);
    const Eigen::Vector3d g = Se3ToSe2(tr.T_world_base(enc[i].stamp));
    const double err = std::hypot(truth_int[i].x - g.x(), truth_int[i].y - g.y());
    if (travelled > 1.0) max_ratio = std::max(max_ratio, err / travelled);
    if (i + 1 == enc.size()) {
      nominal_end = std::hypot(nominal_int[i].x - g.x(), nominal_int[i].y - g.y()) / travelled;
    }
  }
  EXPECT_LT(max_ratio, 0.001) << scenario;    // within 1 mm per metre
  EXPECT_GT(nominal_end, 0.005) << scenario;  // the nominal calibration drifts visibly
  if (cfg.truth.model == WheelModelType::kAckermann) {
    // Steering reads atan(wheelbase * curvature) (no bias or noise here).
    for (size_t i = 0; i < enc.size(); i += 50) {
      const PathState st = tr.At(enc[i].stamp);
      ASSERT_TRUE(enc[i].has_steering);
      EXPECT_NEAR(enc[i].steering_rad, std::atan(cfg.truth.wheelbase_m * st.curvature_per_m),
                  1e-12);
    }
  }
}

TEST(SimMotion, TrueWheelParametersReproduceGroundTruthAckermann) {
  CheckIntegration("corridor_loop", 45.0);  // past two corners
}

TEST(SimMotion, TrueWheelParametersReproduceGroundTruthDifferential) {
  CheckIntegration("room", 25.0);
}

TEST(SimMotion, SlipBurstInflatesTicksOnlyInsideTheWindow) {
  Scenario sc = LoadScenario(ScenarioFile("corridor_loop"));
  const Trajectory tr = Trajectory::Build(sc.path);
  WheelSimConfig cfg = sc.wheels;
  cfg.noise = false;
  const auto plain = SimulateEncoders(tr, cfg, 10.0, 1);
  cfg.slip_bursts.push_back({4.0, 2.0, 0.5, true, false});
  const auto slip = SimulateEncoders(tr, cfg, 10.0, 1);
  ASSERT_EQ(plain.size(), slip.size());
  EXPECT_EQ(plain[350].left_ticks, slip[350].left_ticks);
  const int64_t extra_left = slip.back().left_ticks - plain.back().left_ticks;
  EXPECT_EQ(plain.back().right_ticks, slip.back().right_ticks);
  // 2 s at 0.8 m/s, 50 % extra: about 0.8 m of wheel travel on the left.
  EXPECT_NEAR(extra_left * cfg.truth.MetresPerTickLeft(), 0.8, 0.02);
}

// Two laps: twice the length, the second lap on top of the first (same point, heading one turn
// further), ending where it started; laps on an open path are refused.
TEST(SimMotion, SecondLapRetracesTheFirst) {
  const Scenario sc = LoadScenario(ScenarioFile("corridor_loop"));
  PathConfig two = sc.path;
  two.laps = 2;
  const Trajectory one_lap = Trajectory::Build(sc.path), two_laps = Trajectory::Build(two);
  const double L = one_lap.length_m();
  EXPECT_NEAR(two_laps.length_m(), 2.0 * L, 1e-6);
  for (double s = 0.0; s < L; s += 0.37) {
    const PathState a = two_laps.StateAtArcLength(s), b = two_laps.StateAtArcLength(s + L);
    EXPECT_LT((a.position_m - b.position_m).norm(), 1e-9) << "s = " << s;
    EXPECT_NEAR(b.heading_change_rad - a.heading_change_rad, 2.0 * M_PI, 1e-9) << "s = " << s;
  }
  const Eigen::Isometry3d end = two_laps.T_world_base(two_laps.duration_s());
  EXPECT_LT((end.translation() - two_laps.T_world_base(0.0).translation()).norm(), 1e-6);
  PathConfig open;
  open.waypoints_m = {{0, 0}, {5, 0}};
  open.laps = 2;
  EXPECT_THROW(Trajectory::Build(open), std::invalid_argument);
}

TEST(SimMotion, ClosedPathRejectsTooLargeCornerRadius) {
  PathConfig p;
  p.waypoints_m = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  p.closed = true;
  p.corner_radius_m = 0.8;
  EXPECT_THROW(Trajectory::Build(p), std::invalid_argument);
}

}  // namespace
}  // namespace tofslam::sim
