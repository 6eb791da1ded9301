// Slip detection (frontend/odometry_consistency.h): a synthetic slip is flagged where ICP observes
// and not where it is blind, the flagged odometry keeps its information in the blind directions,
// the false-alarm rate matches the configured probability, and encoder dropouts are found.
#include "frontend/odometry_consistency.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <random>

namespace tofslam::frontend {
namespace {

Vector6d Sigmas(double x, double y, double z, double roll, double pitch, double yaw) {
  return (Vector6d() << x, y, z, roll, pitch, yaw).finished();
}

Matrix6d CovarianceOf(const Vector6d& sigma) { return sigma.cwiseAbs2().asDiagonal(); }

// A 0.2 m step of a planar robot: odometry sigmas of wheels (z, roll, pitch fixed small).
const Vector6d kOdoSigma = Sigmas(0.004, 0.003, 0.001, 0.001, 0.001, 0.003);
// ICP in a corner: every direction observed. Along a wall parallel to x: x nearly blind.
const Vector6d kIcpSigmaCorner = Sigmas(0.002, 0.002, 0.002, 0.002, 0.002, 0.001);
const Vector6d kIcpSigmaWall = Sigmas(0.5, 0.002, 0.002, 0.002, 0.002, 0.001);

Eigen::Isometry3d Step(double x, double y, double yaw) { return Se2ToSe3(x, y, yaw); }

TEST(OdometryConsistency, ChiSquareQuantileMatchesTables) {
  EXPECT_NEAR(ChiSquareQuantile(1, 0.001), 10.828, 2e-3);
  EXPECT_NEAR(ChiSquareQuantile(2, 0.05), 5.991, 2e-3);
  EXPECT_NEAR(ChiSquareQuantile(3, 0.001), 16.266, 2e-3);
  EXPECT_NEAR(ChiSquareQuantile(6, 0.001), 22.458, 2e-3);
  EXPECT_NEAR(ChiSquareQuantile(4, 0.5), 3.357, 2e-3);
}

TEST(OdometryConsistency, SlipIsFlaggedWhereIcpObserves) {
  OdometryConsistencyConfig config;
  const Matrix6d info_icp = CovarianceOf(kIcpSigmaCorner).inverse();
  // 30 % slip: the wheels report 0.26 m for a 0.2 m step.
  const OdometryConsistencyResult slip = CheckOdometryAgainstIcp(
      Step(0.26, 0.0, 0.0), CovarianceOf(kOdoSigma), Step(0.2, 0.0, 0.0), info_icp, config);
  EXPECT_TRUE(slip.checked);
  EXPECT_EQ(slip.observed_dims,
            3);  // x, y, yaw (z, roll, pitch: ICP is no sharper than the wheels)
  EXPECT_FALSE(slip.consistent);
  EXPECT_GT(slip.chi2, slip.gate_chi2);
  // The flagged odometry carries (almost) no planar information any more: ICP decides.
  const Matrix6d info_after = slip.odometry_covariance.inverse();
  const Matrix6d info_odo = CovarianceOf(kOdoSigma).inverse();
  for (int i : {0, 1, 5}) EXPECT_LT(info_after(i, i), 1e-5 * info_odo(i, i)) << i;
  EXPECT_NEAR(info_after(2, 2), info_odo(2, 2), 1e-6 * info_odo(2, 2));  // z kept
  // A one-sigma disagreement passes and keeps the covariance unchanged.
  const OdometryConsistencyResult ok = CheckOdometryAgainstIcp(
      Step(0.204, 0.002, 0.001), CovarianceOf(kOdoSigma), Step(0.2, 0.0, 0.0), info_icp, config);
  EXPECT_TRUE(ok.consistent);
  EXPECT_TRUE(ok.odometry_covariance.isApprox(CovarianceOf(kOdoSigma)));
}

TEST(OdometryConsistency, BlindDirectionKeepsTheWheels) {
  OdometryConsistencyConfig config;
  const Matrix6d info_icp = CovarianceOf(kIcpSigmaWall).inverse();
  const Matrix6d info_odo = CovarianceOf(kOdoSigma).inverse();
  // Slip along the wall: ICP cannot tell, so nothing is flagged.
  const OdometryConsistencyResult along = CheckOdometryAgainstIcp(
      Step(0.26, 0.0, 0.0), CovarianceOf(kOdoSigma), Step(0.2, 0.0, 0.0), info_icp, config);
  EXPECT_EQ(along.observed_dims, 2);  // y and yaw
  EXPECT_TRUE(along.consistent);
  // Sideways skid (2 cm) and heading error: flagged, and the odometry keeps its x information
  // while losing y and yaw.
  const OdometryConsistencyResult skid = CheckOdometryAgainstIcp(
      Step(0.2, 0.02, 0.02), CovarianceOf(kOdoSigma), Step(0.2, 0.0, 0.0), info_icp, config);
  EXPECT_FALSE(skid.consistent);
  const Matrix6d info_after = skid.odometry_covariance.inverse();
  EXPECT_NEAR(info_after(0, 0), info_odo(0, 0), 1e-6 * info_odo(0, 0));
  EXPECT_LT(info_after(1, 1), 1e-5 * info_odo(1, 1));
  EXPECT_LT(info_after(5, 5), 1e-5 * info_odo(5, 5));
}

TEST(OdometryConsistency, FalseAlarmRateMatchesTheConfiguredProbability) {
  OdometryConsistencyConfig config;
  config.false_alarm_probability = 0.05;
  const Matrix6d cov_odo = CovarianceOf(kOdoSigma);
  const Matrix6d cov_icp = CovarianceOf(kIcpSigmaWall);
  const Matrix6d L_odo = cov_odo.llt().matrixL(), L_icp = cov_icp.llt().matrixL();
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Isometry3d T_true = Step(0.2, 0.01, 0.05);
  int flagged = 0;
  const int trials = 4000;
  for (int i = 0; i < trials; ++i) {
    Vector6d a, b;
    for (int k = 0; k < 6; ++k) {
      a(k) = n(rng);
      b(k) = n(rng);
    }
    const OdometryConsistencyResult r = CheckOdometryAgainstIcp(
        T_true * ExpSE3(L_odo * a), cov_odo, T_true * ExpSE3(L_icp * b), cov_icp.inverse(), config);
    if (!r.consistent) ++flagged;
  }
  EXPECT_NEAR(static_cast<double>(flagged) / trials, 0.05, 0.015);
}

TEST(OdometryConsistency, DisabledChecksNothing) {
  OdometryConsistencyConfig config;
  config.enabled = false;
  const OdometryConsistencyResult r =
      CheckOdometryAgainstIcp(Step(0.5, 0, 0), CovarianceOf(kOdoSigma), Step(0.2, 0, 0),
                              CovarianceOf(kIcpSigmaCorner).inverse(), config);
  EXPECT_FALSE(r.checked);
  EXPECT_TRUE(r.consistent);
}

TEST(OdometryConsistency, ConfigValidation) {
  OdometryConsistencyConfig c;
  EXPECT_EQ(c.Validate(), "");
  c.min_information_ratio = 0;
  EXPECT_NE(c.Validate().find("min_information_ratio"), std::string::npos);
  c = {};
  c.false_alarm_probability = 1.0;
  EXPECT_NE(c.Validate().find("false_alarm_probability"), std::string::npos);
  c = {};
  c.inflation_factor = 0.5;
  EXPECT_NE(c.Validate().find("inflation_factor"), std::string::npos);
  c = {};
  c.max_encoder_gap_s = -1;
  EXPECT_NE(c.Validate().find("max_encoder_gap_s"), std::string::npos);
  c = {};
  c.max_guess_extrapolation_s = -1;
  EXPECT_NE(c.Validate().find("max_guess_extrapolation_s"), std::string::npos);
}

TEST(OdometryConsistency, EncoderGapMonitorFindsDropouts) {
  EncoderGapMonitor m(0.5);
  for (int k = 0; k <= 100; ++k) m.Add(k * 0.01);        // 0 .. 1 s at 100 Hz
  for (int k = 0; k <= 100; ++k) m.Add(5.0 + k * 0.01);  // dropout 1 .. 5 s
  EXPECT_EQ(m.gaps(), 1u);
  EXPECT_FALSE(m.GapWithin(0.2, 0.9));
  EXPECT_TRUE(m.GapWithin(0.9, 5.1));
  EXPECT_TRUE(m.GapWithin(2.0, 3.0));
  EXPECT_FALSE(m.GapWithin(5.05, 5.9));
  m.DropBefore(6.0);
  EXPECT_EQ(m.gaps(), 0u);
}

}  // namespace
}  // namespace tofslam::frontend
