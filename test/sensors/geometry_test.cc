// SE(3) and planar helpers, tested by invariants (Sophus style).
#include "sensors/geometry.h"

#include <gtest/gtest.h>

#include <random>

namespace tofslam {
namespace {

Eigen::Isometry3d RandomPose(std::mt19937& rng, double angle) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Vector3d axis(n(rng), n(rng), n(rng));
  axis.normalize();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
  T.translation() = Eigen::Vector3d(n(rng), n(rng), n(rng));
  return T;
}

double PoseDistance(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.matrix() - b.matrix()).norm();
}

TEST(Geometry, ExpLogRoundTripAtManyAngles) {
  std::mt19937 rng(7);
  for (double angle : {0.0, 1e-12, 1e-8, 1e-5, 0.1, 1.0, 2.5, M_PI - 1e-3, M_PI - 1e-7}) {
    for (int i = 0; i < 20; ++i) {
      const Eigen::Isometry3d T = RandomPose(rng, angle);
      const Eigen::Isometry3d T2 = ExpSE3(LogSE3(T));
      EXPECT_LT(PoseDistance(T, T2), 1e-6) << "angle " << angle;
    }
  }
}

TEST(Geometry, LogExpRoundTripAndTangentOrderIsTranslationFirst) {
  Vector6d xi;
  xi << 0.3, -0.2, 0.1, 0.0, 0.0, 0.0;
  const Eigen::Isometry3d T = ExpSE3(xi);
  // Pure translation: the first three entries are the translation.
  EXPECT_NEAR((T.translation() - Eigen::Vector3d(0.3, -0.2, 0.1)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(RotationAngle(T), 0.0, 1e-12);
  xi << 0, 0, 0, 0.0, 0.0, 0.5;  // pure yaw
  EXPECT_NEAR(YawOf(ExpSE3(xi)), 0.5, 1e-12);
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 0.7);
  for (int i = 0; i < 50; ++i) {
    for (int k = 0; k < 6; ++k) xi[k] = n(rng);
    if (xi.tail<3>().norm() > 3.0) continue;
    EXPECT_LT((LogSE3(ExpSE3(xi)) - xi).norm(), 1e-9);
  }
}

TEST(Geometry, LogNearPiHasAnglePi) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d(0, 0, 1)).toRotationMatrix();
  EXPECT_NEAR(LogSE3(T).tail<3>().norm(), M_PI, 1e-9);
  EXPECT_LT(PoseDistance(ExpSE3(LogSE3(T)), T), 1e-9);
}

TEST(Geometry, AdjointMatchesConjugation) {
  std::mt19937 rng(11);
  const Eigen::Isometry3d T = RandomPose(rng, 0.8);
  Vector6d xi;
  xi << 0.1, 0.2, -0.3, 0.05, -0.02, 0.1;
  const Eigen::Isometry3d lhs = ExpSE3(AdjointSE3(T) * xi);
  const Eigen::Isometry3d rhs = T * ExpSE3(xi) * T.inverse();
  EXPECT_LT(PoseDistance(lhs, rhs), 1e-9);
}

TEST(Geometry, InterpolationEndPointsAndMidpoint) {
  std::mt19937 rng(5);
  const Eigen::Isometry3d A = RandomPose(rng, 0.3);
  const Eigen::Isometry3d B = RandomPose(rng, 1.2);
  EXPECT_LT(PoseDistance(InterpolatePose(A, B, 0.0), A), 1e-12);
  EXPECT_LT(PoseDistance(InterpolatePose(A, B, 1.0), B), 1e-12);
  EXPECT_LT(PoseDistance(InterpolatePoseAt(10.0, A, 12.0, B, 10.0), A), 1e-12);
  EXPECT_LT(PoseDistance(InterpolatePoseAt(10.0, A, 12.0, B, 12.0), B), 1e-12);
  const Eigen::Isometry3d M = InterpolatePoseAt(10.0, A, 12.0, B, 11.0);
  EXPECT_LT((M.translation() - 0.5 * (A.translation() + B.translation())).norm(), 1e-12);
  // Slerp: the midpoint rotation is half way (equal angles to both ends).
  EXPECT_NEAR(RotationAngle(A.inverse() * M), RotationAngle(M.inverse() * B), 1e-9);
  // Clamped outside [t0, t1].
  EXPECT_LT(PoseDistance(InterpolatePoseAt(10.0, A, 12.0, B, 20.0), B), 1e-12);
}

TEST(Geometry, PlanarHelpersRoundTrip) {
  for (double yaw : {-3.0, -1.0, 0.0, 0.5, 3.1}) {
    const Eigen::Isometry3d T = Se2ToSe3(1.5, -2.0, yaw);
    const Eigen::Vector3d p = Se3ToSe2(T);
    EXPECT_NEAR(p.x(), 1.5, 1e-12);
    EXPECT_NEAR(p.y(), -2.0, 1e-12);
    EXPECT_NEAR(p.z(), yaw, 1e-12);
    EXPECT_NEAR(T.translation().z(), 0.0, 0.0);
  }
  EXPECT_NEAR(WrapAngle(3 * M_PI), M_PI, 1e-12);
  EXPECT_NEAR(WrapAngle(-3 * M_PI + 0.1), -M_PI + 0.1, 1e-12);
}

}  // namespace
}  // namespace tofslam
