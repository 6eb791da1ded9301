// The pieces every Ceres problem of the backend builds from (the sliding window and the global
// keyframe graph): a pose as translation + quaternion parameter blocks, the odometry factor with
// or without its calibration offsets, the configured robust loss, a diagonal information matrix,
// and the problem options. Backend-internal: only the .cc files that define problems include it.
#pragma once

#include <ceres/loss_function.h>
#include <ceres/problem.h>

#include <Eigen/Geometry>
#include <vector>

#include "backend/estimator_config.h"  // RobustLossConfig
#include "backend/pose_factors.h"
#include "sensors/geometry.h"      // Matrix6d, Vector6d
#include "sensors/measurements.h"  // RelativePoseMeasurement

namespace tofslam::backend {

// A pose's parameter blocks: t (3) and q (4, x y z w, on Ceres' quaternion manifold).
struct PoseBlock {
  double t[3] = {0, 0, 0};
  double q[4] = {0, 0, 0, 1};
  void Set(const Eigen::Isometry3d& T) {
    Eigen::Map<Eigen::Vector3d> tm(t);
    tm = T.translation();
    Eigen::Map<Eigen::Quaterniond> qm(q);
    qm = Eigen::Quaterniond(T.linear()).normalized();
  }
  Eigen::Isometry3d Get() const {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::Map<const Eigen::Quaterniond>(q).normalized().toRotationMatrix();
    T.translation() = Eigen::Map<const Eigen::Vector3d>(t);
    return T;
  }
};

// The odometry calibration offsets c a problem estimates (CalibratedOdometryFactor), in units of
// their prior sigmas; their N(0, I) prior is added with the first odometry that carries them.
struct OdometryCalibrationBlock {
  double c[3] = {0, 0, 0};
  bool in_problem = false;
  // For EstimatorStats::odometry_calibration: empty until an odometry carried the offsets.
  std::vector<double> Estimate() const {
    return in_problem ? std::vector<double>(c, c + 3) : std::vector<double>{};
  }
};

// The odometry factor from keyframe a to b: with c estimated when `calibration` is given and the
// measurement carries calibration Jacobians, else with the measurement's total information.
inline ceres::ResidualBlockId AddOdometryFactor(ceres::Problem* problem,
                                                const RelativePoseMeasurement& odometry,
                                                PoseBlock* a, PoseBlock* b,
                                                OdometryCalibrationBlock* calibration) {
  if (calibration == nullptr || !odometry.HasCalibration()) {
    return problem->AddResidualBlock(
        RelativePoseFactor::Create(odometry.T_a_b, odometry.information), nullptr, a->t, a->q, b->t,
        b->q);
  }
  if (!calibration->in_problem) {
    problem->AddResidualBlock(CalibrationPriorFactor::Create(), nullptr, calibration->c);
    calibration->in_problem = true;
  }
  return problem->AddResidualBlock(
      CalibratedOdometryFactor::Create(odometry.T_a_b, odometry.information_given_calibration,
                                       odometry.calibration_jacobian),
      nullptr, a->t, a->q, b->t, b->q, calibration->c);
}

// The odometry's motion with the current offsets applied, T_a_b Exp(G c) (an initial guess).
inline Eigen::Isometry3d CorrectedOdometry(const RelativePoseMeasurement& odometry,
                                           const OdometryCalibrationBlock* calibration) {
  if (calibration == nullptr || !calibration->in_problem) return odometry.T_a_b;
  const Vector6d d =
      odometry.calibration_jacobian * Eigen::Map<const Eigen::Vector3d>(calibration->c);
  return odometry.T_a_b * ExpSE3(d);
}

// nullptr (squared loss) for RobustLoss::kNone; the problem owns the loss.
inline ceres::LossFunction* MakeLoss(const RobustLossConfig& c) {
  switch (c.type) {
    case RobustLoss::kHuber:
      return new ceres::HuberLoss(c.scale_sigma);
    case RobustLoss::kCauchy:
      return new ceres::CauchyLoss(c.scale_sigma);
    case RobustLoss::kNone:
      break;
  }
  return nullptr;
}

// Information of independent translation (m) and rotation (rad) errors.
inline Matrix6d DiagonalInformation(double sigma_m, double sigma_rad) {
  Vector6d d;
  d << Eigen::Vector3d::Constant(1.0 / (sigma_m * sigma_m)),
      Eigen::Vector3d::Constant(1.0 / (sigma_rad * sigma_rad));
  return d.asDiagonal();
}

// Fast block removal (windows slide); one quaternion manifold shared by all poses, not owned.
inline ceres::Problem::Options ProblemOptions() {
  ceres::Problem::Options o;
  o.enable_fast_removal = true;
  o.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  return o;
}

}  // namespace tofslam::backend
