// The window, the global keyframe graph and the Kalman filter estimate the odometry's calibration
// offsets (a wheel scale and a steering zero, shared by every increment) from ICP, on a seeded
// synthetic corridor run whose ICP is blind along the corridor except at the corners: the offsets
// are recovered and the trajectory is closer to the truth than when each increment counts them as
// noise.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "backend/estimator.h"
#include "backend/global_keyframe_graph.h"
#include "synthetic_run.h"

namespace tofslam::backend {
namespace {

// A rectangle of straight legs joined by 90 degree arcs, keyframes 0.3 m apart; the odometry is
// the truth bent by the offsets c_true (T_meas = T_true Exp(-G c_true)) plus small noise, ICP
// sees heading and the lateral offset everywhere and the along-track motion only on the arcs.
struct CalibrationRun {
  std::vector<KeyframeMeasurements> keyframes;
  std::map<int64_t, Eigen::Isometry3d> truth;
  EstimatorOptions options;
};

// Planar arc of length d turning by phi.
Eigen::Isometry3d Arc(double d, double phi) {
  if (phi == 0.0) return Se2ToSe3(d, 0.0, 0.0);
  return Se2ToSe3(d * std::sin(phi) / phi, d * (1.0 - std::cos(phi)) / phi, phi);
}

CalibrationRun MakeCorridorRun(const Eigen::Vector3d& c_true, uint32_t seed) {
  CalibrationRun run;
  std::mt19937 rng(seed);
  const double step = 0.3, wheelbase = 0.95, scale_sigma = 0.02, steering_sigma = 0.005;
  std::vector<std::pair<double, double>> motions;  // (distance, heading change) per keyframe
  for (int leg = 0; leg < 4; ++leg) {
    for (int i = 0; i < 50; ++i) motions.push_back({step, 0.0});
    for (int i = 0; i < 6; ++i) motions.push_back({step, M_PI / 2 / 6});
  }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  run.options.has_initial_pose = true;
  run.options.T_base_cam = testing::CameraInBase();
  const Vector6d odo_sigma = (Vector6d() << 0.002, 0.002, 0.001, 0.001, 0.001, 0.001).finished();
  for (size_t k = 0; k <= motions.size(); ++k) {
    KeyframeMeasurements m;
    m.keyframe_id = static_cast<int64_t>(k);
    m.stamp = 0.5 * k;
    if (k > 0) {
      const auto [d, phi] = motions[k - 1];
      const Eigen::Isometry3d dT = Arc(d, phi);
      T = T * dT;
      // Columns: steering zero (heading d / L per radian), wheel scale (the whole increment).
      Eigen::Matrix<double, 6, 3> G = Eigen::Matrix<double, 6, 3>::Zero();
      G(5, 0) = d / wheelbase * steering_sigma;
      G(0, 1) = dT.translation().x() * scale_sigma;
      G(1, 1) = dT.translation().y() * scale_sigma;
      G(5, 1) = phi * scale_sigma;
      m.odometry.emplace();
      m.odometry->T_a_b = dT * ExpSE3(-G * c_true) * ExpSE3(testing::SampleTangent(rng, odo_sigma));
      const Matrix6d R = odo_sigma.cwiseAbs2().asDiagonal();
      m.odometry->calibration_jacobian = G;
      m.odometry->information_given_calibration = R.inverse();
      m.odometry->information = (R + G * G.transpose()).inverse();
      // ICP: 1 mm and 0.5 mrad where it sees; along the corridor 0.5 m (blind).
      const bool corner = phi > 0;
      const Vector6d icp_sigma =
          (Vector6d() << (corner ? 0.002 : 0.5), 0.002, 0.002, 0.001, 0.001, 0.0005).finished();
      Vector6d noise = testing::SampleTangent(rng, icp_sigma);
      if (!corner) noise(0) = 0.0;  // a blind direction keeps the prediction
      m.icp.emplace();
      m.icp->T_a_b = dT * ExpSE3(noise);
      m.icp->information = testing::InformationOf(icp_sigma);
    }
    run.truth[m.keyframe_id] = T;
    run.keyframes.push_back(m);
  }
  return run;
}

double PositionRmse(const std::map<int64_t, Eigen::Isometry3d>& est,
                    const std::map<int64_t, Eigen::Isometry3d>& truth) {
  double sum = 0.0;
  for (const auto& [id, T] : truth)
    sum += (est.at(id).translation() - T.translation()).squaredNorm();
  return std::sqrt(sum / truth.size());
}

// One estimator ("window" or "kf") over the run, estimating the offsets or not.
struct EstimatorRun {
  double rmse = 0.0;
  std::vector<double> offsets;
};
EstimatorRun RunEstimator(const std::string& mode, const CalibrationRun& run, bool estimate) {
  EstimatorOptions o = run.options;
  o.window.estimate_odometry_calibration = estimate;
  o.window.max_solve_time_s = 10.0;
  auto estimator = CreateEstimator(mode, o);
  for (const auto& m : run.keyframes) estimator->AddKeyframe(m);
  estimator->Finish();
  return {PositionRmse(estimator->Poses(), run.truth), estimator->Stats().odometry_calibration};
}

// The offsets within 0.15 prior sigmas of the truth; the right/left ratio, which no increment
// depends on, stays at its prior.
void ExpectOffsets(const std::vector<double>& c, const Eigen::Vector3d& c_true) {
  ASSERT_EQ(c.size(), 3u);
  EXPECT_NEAR(c[0], c_true(0), 0.15);
  EXPECT_NEAR(c[1], c_true(1), 0.15);
  EXPECT_NEAR(c[2], 0.0, 1e-6);
}

// With the offsets estimated, the estimator recovers them and its trajectory is closer to the
// truth than when each increment counts them as noise.
void ExpectCalibrationHelps(const std::string& mode, const Eigen::Vector3d& c_true, uint32_t seed) {
  const CalibrationRun run = MakeCorridorRun(c_true, seed);
  const EstimatorRun off = RunEstimator(mode, run, false);
  const EstimatorRun on = RunEstimator(mode, run, true);
  EXPECT_TRUE(off.offsets.empty());
  ExpectOffsets(on.offsets, c_true);
  EXPECT_LT(on.rmse, 0.7 * off.rmse) << mode << ": " << on.rmse << " vs " << off.rmse;
}

// A fixed-lag window cannot undo the drift it finalized before the offsets were learned, so its
// gain is smaller than the graph's below (0.11 against 0.20 m at this seed).
TEST(OdometryCalibration, WindowRecoversTheOffsetsAndTheTrajectory) {
  ExpectCalibrationHelps("window", {0.9, 0.8, 0.0}, 7);  // 0.26 deg steering zero, wheels +1.6 %
}

TEST(OdometryCalibration, GlobalGraphEstimatesTheOffsetsToo) {
  const Eigen::Vector3d c_true(-0.7, 1.1, 0.0);
  const CalibrationRun run = MakeCorridorRun(c_true, 8);
  std::map<bool, double> rmse;
  for (const bool estimate : {false, true}) {
    EstimatorOptions o = run.options;
    o.window.estimate_odometry_calibration = estimate;
    GlobalKeyframeGraph graph(o, GlobalGraphConfig{});
    // Guesses from the odometry alone: the graph has to find the offsets itself.
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    for (const auto& m : run.keyframes) {
      if (m.odometry.has_value()) T = T * m.odometry->T_a_b;
      graph.AddKeyframe(m, T);
    }
    ASSERT_TRUE(graph.Optimize().solved);
    rmse[estimate] = PositionRmse(graph.Poses(), run.truth);
    if (estimate) {
      const std::vector<double> c = graph.Stats().odometry_calibration;
      ASSERT_EQ(c.size(), 3u);
      EXPECT_NEAR(c[0], c_true(0), 0.15);
      EXPECT_NEAR(c[1], c_true(1), 0.15);
    }
  }
  EXPECT_LT(rmse[true], 0.5 * rmse[false]) << rmse[true] << " vs " << rmse[false];
}

TEST(OdometryCalibration, KalmanFilterEstimatesTheOffsetsToo) {
  ExpectCalibrationHelps("kf", {0.8, -0.9, 0.0}, 9);
}

}  // namespace
}  // namespace tofslam::backend
