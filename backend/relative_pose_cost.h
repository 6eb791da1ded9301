// RelativePoseFactor and CalibratedOdometryFactor as Ceres cost functions with analytic
// Jacobians: the functors' residuals, and the exact derivatives of their polynomials in the
// ambient quaternion coordinates (x y z w), so that Ceres' manifold gives the same tangent
// Jacobians as automatic differentiation, without its 14- and 17-wide jets.
#pragma once

#include <ceres/sized_cost_function.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "backend/pose_factors.h"

namespace tofslam::backend {

// Blocks t_world_a (3), q_world_a (4), t_world_b (3), q_world_b (4).
class RelativePoseCost final : public ceres::SizedCostFunction<6, 3, 4, 3, 4> {
 public:
  RelativePoseCost(const Eigen::Isometry3d& T_a_b, const Matrix6d& sqrt_information);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  const RelativePoseFactor factor_;
  const Eigen::Matrix3d R_ab_meas_inv_;
  const Eigen::Matrix4d L_q_ab_meas_inv_;  // left-multiplication matrix of q_ab_meas^-1
};

// Blocks as RelativePoseCost, then the calibration offsets c (3).
class CalibratedOdometryCost final : public ceres::SizedCostFunction<6, 3, 4, 3, 4, 3> {
 public:
  CalibratedOdometryCost(const Eigen::Isometry3d& T_a_b, const Matrix6d& sqrt_information,
                         const Eigen::Matrix<double, 6, 3>& calibration_jacobian);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  const RelativePoseCost relative_;
  const Eigen::Matrix<double, 6, 3> sqrt_info_G_;
};

}  // namespace tofslam::backend
