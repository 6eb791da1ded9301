// Step errors: synthetic drives with a known scale error, heading bias, alternating heading noise
// and turns, so each number is what it claims (bias, spread, lag-1 autocorrelation, the turn
// filter).
#include "apps/eval/step_errors.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace tofslam::eval {
namespace {

Eigen::Isometry3d Yaw(double deg) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

Eigen::Isometry3d Forward(double m) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation().x() = m;
  return T;
}

// A drive of `steps` steps of 0.1 m forward, turning turn_deg(k) before step k; the estimate
// drives each step `scale` as far and turns heading_error_deg(k) more.
template <class Turn, class HeadingError>
void Drive(int steps, double scale, Turn turn_deg, HeadingError heading_error_deg,
           std::vector<StampedPose>* gt, std::vector<StampedPose>* est) {
  Eigen::Isometry3d Q = Eigen::Isometry3d::Identity(), P = Q;
  // Off the origin and rotated, so that nothing relies on the world frame being the start's.
  const Eigen::Isometry3d T_world_start = Eigen::Translation3d(3.0, -1.0, 0.5) * Yaw(40.0);
  for (int k = 0; k <= steps; ++k) {
    gt->push_back({0.1 * k, T_world_start * Q});
    est->push_back({0.1 * k, T_world_start * P});
    Q = Q * Yaw(turn_deg(k)) * Forward(0.1);
    P = P * Yaw(turn_deg(k)) * Forward(0.1 * scale) * Yaw(heading_error_deg(k));
  }
}

TEST(StepErrors, AScaleErrorIsAnAlongTrackBiasOfThatFraction) {
  std::vector<StampedPose> gt, est;
  Drive(
      50, 0.99, [](int) { return 0.0; }, [](int) { return 0.0; }, &gt, &est);
  const StepErrors r = EvaluateSteps(gt, est, {});
  ASSERT_EQ(r.steps, 50u) << r.failure;
  EXPECT_NEAR(r.step_length_mean_m, 0.1, 1e-12);
  EXPECT_NEAR(r.along_bias_m, -0.001, 1e-12);
  EXPECT_NEAR(r.along_bias_fraction, -0.01, 1e-10);
  EXPECT_NEAR(r.along_std_m, 0.0, 1e-12);
  EXPECT_NEAR(r.lateral_rms_m, 0.0, 1e-12);
  EXPECT_NEAR(r.heading_bias_deg, 0.0, 1e-10);
}

TEST(StepErrors, AHeadingErrorOnEveryStepIsABiasWithoutSpread) {
  std::vector<StampedPose> gt, est;
  Drive(
      50, 1.0, [](int) { return 0.0; }, [](int) { return 0.02; }, &gt, &est);
  const StepErrors r = EvaluateSteps(gt, est, {});
  ASSERT_EQ(r.steps, 50u);
  EXPECT_NEAR(r.heading_bias_deg, 0.02, 1e-9);
  EXPECT_NEAR(r.heading_std_deg, 0.0, 1e-9);
  EXPECT_NEAR(r.along_bias_m, 0.0, 1e-12);
}

TEST(StepErrors, AlternatingHeadingErrorsAreNoiseWithNegativeAutocorrelation) {
  std::vector<StampedPose> gt, est;
  Drive(
      50, 1.0, [](int) { return 0.0; }, [](int k) { return k % 2 ? 0.05 : -0.05; }, &gt, &est);
  const StepErrors r = EvaluateSteps(gt, est, {});
  ASSERT_EQ(r.steps, 50u);
  EXPECT_NEAR(r.heading_bias_deg, 0.0, 1e-9);
  EXPECT_NEAR(r.heading_std_deg, 0.05, 1e-9);
  EXPECT_NEAR(r.heading_lag1_autocorrelation, -49.0 / 50.0, 1e-6);
}

TEST(StepErrors, TheTurnFilterKeepsOnlyTheStraightSteps) {
  // A 90 deg corner over steps 20-29 (9 deg before each), straight elsewhere; the estimate turns
  // 0.1 deg too far on every step.
  std::vector<StampedPose> gt, est;
  auto turn = [](int k) { return k >= 20 && k < 30 ? 9.0 : 0.0; };
  Drive(
      50, 1.0, turn, [](int) { return 0.1; }, &gt, &est);
  StepErrorOptions o;
  EXPECT_EQ(EvaluateSteps(gt, est, o).steps, 50u);
  o.max_turn_deg = 1.0;
  const StepErrors straight = EvaluateSteps(gt, est, o);
  EXPECT_EQ(straight.steps, 40u);
  EXPECT_NEAR(straight.heading_bias_deg, 0.1, 1e-9);
  EXPECT_NEAR(straight.along_bias_m, 0.0, 1e-9);
}

TEST(StepErrors, TooFewStepsAndBadOptionsAreSaid) {
  std::vector<StampedPose> gt, est;
  Drive(
      1, 1.0, [](int) { return 0.0; }, [](int) { return 0.0; }, &gt, &est);
  const StepErrors r = EvaluateSteps(gt, est, {});
  EXPECT_EQ(r.steps, 0u);
  EXPECT_NE(r.failure.find("1 steps kept"), std::string::npos) << r.failure;
  StepErrorOptions bad;
  bad.max_turn_deg = 200.0;
  EXPECT_NE(bad.Validate().find("max_turn_deg"), std::string::npos);
  EXPECT_THROW(EvaluateSteps(gt, est, bad), std::invalid_argument);
}

}  // namespace
}  // namespace tofslam::eval
