// The frontend's wheel-calibration estimate (frontend/odometry_calibration_tracker.h): the scale
// is learned from ICP where ICP observes the motion, ICP's echo of the guess along a blind
// direction is no evidence, a slip (no Jacobian) is ignored, and the marginalized information
// has the removed directions as its null space.
#include "frontend/odometry_calibration_tracker.h"

#include <gtest/gtest.h>

namespace tofslam::frontend {
namespace {

constexpr double kStepM = 0.2;
constexpr double kScaleSigma = 0.01;  // 1 % of the distance per prior sigma
constexpr double kTrueScale = 1.016;  // the simulator's wheel radius error

Vector6d Sigmas(double x, double y, double z, double roll, double pitch, double yaw) {
  return (Vector6d() << x, y, z, roll, pitch, yaw).finished();
}

// A straight 0.2 m wheel step along x with its scale column (T_true = T Exp(J c)).
OdometryIncrement WheelStep() {
  OdometryIncrement odo;
  odo.ok = true;
  odo.T_a_b = Se2ToSe3(kStepM, 0.0, 0.0);
  odo.calibration_jacobian(0, 1) = kStepM * kScaleSigma;
  odo.covariance =
      Matrix6d(Sigmas(0.002, 0.002, 0.001, 0.001, 0.001, 0.002).cwiseAbs2().asDiagonal()) +
      odo.calibration_jacobian * odo.calibration_jacobian.transpose();
  return odo;
}

// ICP's information: 2 mm / 1 mrad in every direction (a corner).
Matrix6d IcpInformation() {
  return Sigmas(0.002, 0.002, 0.002, 0.001, 0.001, 0.001).cwiseAbs2().cwiseInverse().asDiagonal();
}

const Vector6d kAlongX = (Vector6d() << 1, 0, 0, 0, 0, 0).finished();
const Eigen::Isometry3d kTrueStep = Se2ToSe3(kTrueScale * kStepM, 0.0, 0.0);

TEST(OdometryCalibrationTracker, ScaleIsLearnedWhereIcpObservesTheMotion) {
  OdometryCalibrationTracker tracker;
  EXPECT_TRUE(tracker.offsets().isZero());
  for (int i = 0; i < 400; ++i) tracker.Add(WheelStep(), kTrueStep, IcpInformation(), {});
  EXPECT_EQ(tracker.increments(), 400);
  EXPECT_NEAR(1.0 + tracker.offsets()[1] * kScaleSigma, kTrueScale, 0.001);
  EXPECT_NEAR(tracker.offsets()[0], 0.0, 1e-9);  // no steering column: nothing learned there
  EXPECT_NEAR(tracker.Calibrated(WheelStep()).translation().x(), kTrueScale * kStepM, 2e-4);
}

// Along a corridor ICP keeps its guess (the nominal step) and claims millimetres of information
// there. Given as degenerate, that echo does not drag the scale back to nominal.
TEST(OdometryCalibrationTracker, EchoOfTheGuessAlongABlindDirectionIsNoEvidence) {
  OdometryCalibrationTracker with_directions, without;
  for (int i = 0; i < 400; ++i) {
    const bool corner = i % 4 == 0;
    const Eigen::Isometry3d T_icp = corner ? kTrueStep : WheelStep().T_a_b;
    const std::vector<Vector6d> degenerate =
        corner ? std::vector<Vector6d>{} : std::vector{kAlongX};
    with_directions.Add(WheelStep(), T_icp, IcpInformation(), degenerate);
    without.Add(WheelStep(), T_icp, IcpInformation(), {});
  }
  EXPECT_NEAR(1.0 + with_directions.offsets()[1] * kScaleSigma, kTrueScale, 0.001);
  EXPECT_LT(1.0 + without.offsets()[1] * kScaleSigma, 1.006);  // three echoes per observation
}

TEST(OdometryCalibrationTracker, FlaggedOrUncalibratedIncrementsAreIgnored) {
  OdometryCalibrationTracker tracker;
  OdometryIncrement slip = WheelStep();
  slip.calibration_jacobian.setZero();  // what slip detection leaves on a flagged increment
  tracker.Add(slip, kTrueStep, IcpInformation(), {});
  OdometryIncrement failed = WheelStep();
  failed.ok = false;
  tracker.Add(failed, kTrueStep, IcpInformation(), {});
  EXPECT_EQ(tracker.increments(), 0);
  EXPECT_TRUE(tracker.offsets().isZero());
  EXPECT_TRUE(tracker.Calibrated(WheelStep()).isApprox(WheelStep().T_a_b));
}

TEST(OdometryCalibrationTracker, MarginalizedInformationHasTheDirectionsAsNullSpace) {
  Matrix6d A = Matrix6d::Random();
  const Matrix6d info = A * A.transpose() + Matrix6d::Identity();
  Vector6d d = Vector6d::Random().normalized();
  const Matrix6d reduced = InformationWithout(info, {d});
  EXPECT_LT((reduced * d).norm(), 1e-9 * info.norm());
  EXPECT_TRUE(reduced.isApprox(reduced.transpose()));
  // Diagonal information without x: the same, with x's row and column zero.
  const Matrix6d diag = IcpInformation();
  Matrix6d expected = diag;
  expected(0, 0) = 0.0;
  EXPECT_TRUE(InformationWithout(diag, {kAlongX}).isApprox(expected));
  EXPECT_TRUE(InformationWithout(diag, {}).isApprox(diag));
}

}  // namespace
}  // namespace tofslam::frontend
