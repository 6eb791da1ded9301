// Ceres factors on keyframe poses. A pose is a translation block t_world_base (3) and an Eigen
// quaternion block q_world_base (x y z w in memory, ceres::EigenQuaternionManifold).
// Rotation errors use 2·vec(q_err), the rotation vector to first order, so every residual is in
// the [δp, δθ] tangent of sensors/geometry.h and the 6x6 information matrices apply as they are.
#pragma once

#include <ceres/autodiff_cost_function.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "backend/measurement_models.h"
#include "sensors/geometry.h"

namespace tofslam::backend {

// Relative pose between keyframes a and b (odometry and ICP use the same factor):
//   e = [R_ab_meas^T (p_ab_pred - p_ab_meas);  2 vec(q_ab_meas^-1 q_ab_pred)]
// with T_ab_pred = T_world_a^-1 T_world_b, i.e. e ≈ Log(T_ab_meas^-1 T_ab_pred), in b's tangent;
// residual = sqrt_info * e (metres and radians, whitened).
struct RelativePoseFactor {
  RelativePoseFactor(const Eigen::Isometry3d& T_a_b, const Matrix6d& sqrt_information)
      : p_ab(T_a_b.translation()),
        q_ab(Eigen::Quaterniond(T_a_b.linear()).normalized()),
        sqrt_info(sqrt_information) {}

  template <typename T>
  bool operator()(const T* ta, const T* qa, const T* tb, const T* qb, T* residual) const {
    Eigen::Map<const Eigen::Matrix<T, 3, 1>> p_a(ta), p_b(tb);
    Eigen::Map<const Eigen::Quaternion<T>> q_a(qa), q_b(qb);
    const Eigen::Quaternion<T> q_a_inv = q_a.conjugate();
    const Eigen::Matrix<T, 3, 1> p_ab_pred = q_a_inv * (p_b - p_a);
    const Eigen::Quaternion<T> q_ab_pred = q_a_inv * q_b;
    const Eigen::Quaternion<T> q_meas_inv = q_ab.template cast<T>().conjugate();
    const Eigen::Quaternion<T> dq = q_meas_inv * q_ab_pred;
    Eigen::Matrix<T, 6, 1> e;
    e.template head<3>() = q_meas_inv * (p_ab_pred - p_ab.template cast<T>());
    e.template tail<3>() = T(2.0) * dq.vec();
    Eigen::Map<Eigen::Matrix<T, 6, 1>> r(residual);
    r = sqrt_info * e;  // double times jet: no derivative work for the constant matrix
    return true;
  }

  // With analytic Jacobians (backend/relative_pose_cost.h).
  static ceres::CostFunction* Create(const Eigen::Isometry3d& T_a_b, const Matrix6d& information);
  // With automatic differentiation: the reference the analytic Jacobians are tested against.
  static ceres::CostFunction* CreateAutoDiff(const Eigen::Isometry3d& T_a_b,
                                             const Matrix6d& information) {
    return new ceres::AutoDiffCostFunction<RelativePoseFactor, 6, 3, 4, 3, 4>(
        new RelativePoseFactor(T_a_b, SqrtInformation(information)));
  }

  const Eigen::Vector3d p_ab;
  const Eigen::Quaterniond q_ab;
  const Matrix6d sqrt_info;
};

// Odometry whose calibration offsets c are estimated with the poses (c: one block per problem,
// in units of their prior sigmas, sensors/measurements.h): the measurement corrected to first
// order, T_ab = T_ab_meas Exp(G c), gives
//   e = Log(T_ab_meas^-1 T_ab_pred) - G c        (b's tangent, as RelativePoseFactor)
// whitened by the information of the odometry's random part alone: the offsets are then one
// error shared by all increments instead of fresh noise in each.
struct CalibratedOdometryFactor {
  CalibratedOdometryFactor(const Eigen::Isometry3d& T_a_b, const Matrix6d& sqrt_information,
                           const Eigen::Matrix<double, 6, 3>& calibration_jacobian)
      : relative(T_a_b, sqrt_information), sqrt_info_G(sqrt_information * calibration_jacobian) {}

  template <typename T>
  bool operator()(const T* ta, const T* qa, const T* tb, const T* qb, const T* c,
                  T* residual) const {
    Eigen::Matrix<T, 6, 1> e;
    relative(ta, qa, tb, qb, e.data());  // sqrt_info * e_pose
    Eigen::Map<const Eigen::Matrix<T, 3, 1>> offsets(c);
    Eigen::Map<Eigen::Matrix<T, 6, 1>> r(residual);
    r = e - sqrt_info_G * offsets;
    return true;
  }

  // With analytic Jacobians (backend/relative_pose_cost.h).
  static ceres::CostFunction* Create(const Eigen::Isometry3d& T_a_b, const Matrix6d& information,
                                     const Eigen::Matrix<double, 6, 3>& calibration_jacobian);
  static ceres::CostFunction* CreateAutoDiff(
      const Eigen::Isometry3d& T_a_b, const Matrix6d& information,
      const Eigen::Matrix<double, 6, 3>& calibration_jacobian) {
    return new ceres::AutoDiffCostFunction<CalibratedOdometryFactor, 6, 3, 4, 3, 4, 3>(
        new CalibratedOdometryFactor(T_a_b, SqrtInformation(information), calibration_jacobian));
  }

  const RelativePoseFactor relative;
  const Eigen::Matrix<double, 6, 3> sqrt_info_G;  // whitened G, once
};

// The calibration offsets' prior c ~ N(0, I) (they are in units of their prior sigmas).
struct CalibrationPriorFactor {
  template <typename T>
  bool operator()(const T* c, T* residual) const {
    for (int i = 0; i < 3; ++i) residual[i] = c[i];
    return true;
  }
  static ceres::CostFunction* Create() {
    return new ceres::AutoDiffCostFunction<CalibrationPriorFactor, 3, 3>(
        new CalibrationPriorFactor());
  }
};

// Absolute prior on a pose: e ≈ Log(T_world_base_prior^-1 T_world_base), base tangent.
struct PosePriorFactor {
  PosePriorFactor(const Eigen::Isometry3d& T_world_base, const Matrix6d& sqrt_information)
      : p(T_world_base.translation()),
        q(Eigen::Quaterniond(T_world_base.linear()).normalized()),
        sqrt_info(sqrt_information) {}

  template <typename T>
  bool operator()(const T* t, const T* qv, T* residual) const {
    Eigen::Map<const Eigen::Matrix<T, 3, 1>> p_est(t);
    Eigen::Map<const Eigen::Quaternion<T>> q_est(qv);
    const Eigen::Quaternion<T> q_inv = q.template cast<T>().conjugate();
    Eigen::Matrix<T, 6, 1> e;
    e.template head<3>() = q_inv * (p_est - p.template cast<T>());
    e.template tail<3>() = T(2.0) * (q_inv * q_est).vec();
    Eigen::Map<Eigen::Matrix<T, 6, 1>> r(residual);
    r = sqrt_info * e;
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Isometry3d& T_world_base,
                                     const Matrix6d& information) {
    return new ceres::AutoDiffCostFunction<PosePriorFactor, 6, 3, 4>(
        new PosePriorFactor(T_world_base, SqrtInformation(information)));
  }

  const Eigen::Vector3d p;
  const Eigen::Quaterniond q;
  const Matrix6d sqrt_info;
};

// Soft planar-motion prior (ground robots): the base stays on the floor z = 0 and upright.
//   e = [z / sigma_z,  (R_world_base e_z).x / sigma_tilt,  (R_world_base e_z).y / sigma_tilt]
// the last two are roll and pitch to first order.
struct PlanarPriorFactor {
  PlanarPriorFactor(double sigma_z_m, double sigma_tilt_rad)
      : inv_z(1.0 / sigma_z_m), inv_tilt(1.0 / sigma_tilt_rad) {}

  template <typename T>
  bool operator()(const T* t, const T* qv, T* residual) const {
    Eigen::Map<const Eigen::Quaternion<T>> q(qv);
    const Eigen::Matrix<T, 3, 1> up = q * Eigen::Matrix<T, 3, 1>(T(0), T(0), T(1));
    residual[0] = t[2] * T(inv_z);
    residual[1] = up.x() * T(inv_tilt);
    residual[2] = up.y() * T(inv_tilt);
    return true;
  }

  static ceres::CostFunction* Create(double sigma_z_m, double sigma_tilt_rad) {
    return new ceres::AutoDiffCostFunction<PlanarPriorFactor, 3, 3, 4>(
        new PlanarPriorFactor(sigma_z_m, sigma_tilt_rad));
  }

  const double inv_z;
  const double inv_tilt;
};

}  // namespace tofslam::backend
