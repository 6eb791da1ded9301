// Ceres factors for loop closures with switchable constraints (Sünderhauf & Protzel, "Switchable
// Constraints for Robust Pose Graph SLAM", IROS 2012): every loop factor carries a switch
// variable s in [0, 1] that scales its residual, and a prior pulls s towards 1. A wrong closure
// costs less with s near 0 (paying only the prior) than bending the map, so one bad loop cannot
// bend the trajectory; a correct one keeps s near 1.
#pragma once

#include <ceres/autodiff_cost_function.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "backend/pose_factors.h"

namespace tofslam::backend {

// Switched relative pose between keyframes a (older) and b (newer):
//   r = s · sqrt_info · e,   e = [R_ab_meas^T (p_ab_pred - p_ab_meas); 2 vec(q_ab_meas^-1
//   q_ab_pred)]
// e is RelativePoseFactor's error (≈ Log(T_ab_meas^-1 T_ab_pred), b's tangent, metres and
// radians); parameters (t_a, q_a, t_b, q_b, s).
struct SwitchableLoopFactor {
  SwitchableLoopFactor(const Eigen::Isometry3d& T_a_b, const Matrix6d& sqrt_information)
      : relative(T_a_b, sqrt_information) {}

  template <typename T>
  bool operator()(const T* ta, const T* qa, const T* tb, const T* qb, const T* s,
                  T* residual) const {
    if (!relative(ta, qa, tb, qb, residual)) return false;
    for (int i = 0; i < 6; ++i) residual[i] *= s[0];
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Isometry3d& T_a_b, const Matrix6d& information) {
    return new ceres::AutoDiffCostFunction<SwitchableLoopFactor, 6, 3, 4, 3, 4, 1>(
        new SwitchableLoopFactor(T_a_b, SqrtInformation(information)));
  }

  const RelativePoseFactor relative;
};

// Prior of a switch: r = (1 - s) / sigma (dimensionless). sigma = 1 is the value the paper uses.
struct SwitchPriorFactor {
  explicit SwitchPriorFactor(double sigma) : inv_sigma(1.0 / sigma) {}

  template <typename T>
  bool operator()(const T* s, T* residual) const {
    residual[0] = (T(1.0) - s[0]) * T(inv_sigma);
    return true;
  }

  static ceres::CostFunction* Create(double sigma) {
    return new ceres::AutoDiffCostFunction<SwitchPriorFactor, 1, 1>(new SwitchPriorFactor(sigma));
  }

  const double inv_sigma;
};

}  // namespace tofslam::backend
