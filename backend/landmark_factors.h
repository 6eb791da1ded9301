// Ceres factors for landmark observations.
//  - Tag pose (AprilTag): observation T_cam_tag with information in the tag tangent. Prediction
//    T_cam_tag_pred = (T_world_base T_base_cam)^-1 T_world_tag (the inverse view of eqs. (4)-(6));
//    e ≈ Log(T_cam_tag_meas^-1 T_cam_tag_pred). Known tags hold T_world_tag as a constant; unknown
//    tags estimate it as a variable (translation + quaternion blocks).
//  - Range-bearing (planar robots, point landmarks of known position):
//    e = [(|p_xy| - range) / sigma_r,  wrap(atan2(p_y, p_x) - bearing) / sigma_b],
//    p = R_world_base^T (l_world - t_world_base), with the landmark at the base's height.
#pragma once

#include <ceres/autodiff_cost_function.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "backend/pose_factors.h"

namespace tofslam::backend {

namespace internal {
template <typename T>
void TagError(const T* tb, const T* qb, const T* tt, const T* qt, const Eigen::Vector3d& p_bc,
              const Eigen::Quaterniond& q_bc, const Eigen::Vector3d& p_ct_meas,
              const Eigen::Quaterniond& q_ct_meas, const Matrix6d& sqrt_info, T* residual) {
  Eigen::Map<const Eigen::Matrix<T, 3, 1>> p_wb(tb), p_wt(tt);
  Eigen::Map<const Eigen::Quaternion<T>> q_wb(qb), q_wt(qt);
  const Eigen::Quaternion<T> q_wc = q_wb * q_bc.template cast<T>();
  const Eigen::Matrix<T, 3, 1> p_wc = q_wb * p_bc.template cast<T>() + p_wb;
  const Eigen::Quaternion<T> q_cw = q_wc.conjugate();
  const Eigen::Quaternion<T> q_ct = q_cw * q_wt;
  const Eigen::Matrix<T, 3, 1> p_ct = q_cw * (p_wt - p_wc);
  const Eigen::Quaternion<T> q_meas_inv = q_ct_meas.template cast<T>().conjugate();
  Eigen::Matrix<T, 6, 1> e;
  e.template head<3>() = q_meas_inv * (p_ct - p_ct_meas.template cast<T>());
  e.template tail<3>() = T(2.0) * (q_meas_inv * q_ct).vec();
  Eigen::Map<Eigen::Matrix<T, 6, 1>> r(residual);
  r = sqrt_info * e;
}
}  // namespace internal

struct TagObservationData {
  TagObservationData(const Eigen::Isometry3d& T_base_cam, const Eigen::Isometry3d& T_cam_tag,
                     const Matrix6d& information)
      : p_bc(T_base_cam.translation()),
        q_bc(Eigen::Quaterniond(T_base_cam.linear()).normalized()),
        p_ct(T_cam_tag.translation()),
        q_ct(Eigen::Quaterniond(T_cam_tag.linear()).normalized()),
        sqrt_info(SqrtInformation(information)) {}
  Eigen::Vector3d p_bc;
  Eigen::Quaterniond q_bc;
  Eigen::Vector3d p_ct;
  Eigen::Quaterniond q_ct;
  Matrix6d sqrt_info;
};

// Known tag: parameters (t_world_base, q_world_base).
struct KnownTagFactor {
  KnownTagFactor(const TagObservationData& d, const Eigen::Isometry3d& T_world_tag)
      : data(d),
        p_wt(T_world_tag.translation()),
        q_wt(Eigen::Quaterniond(T_world_tag.linear()).normalized()) {}

  template <typename T>
  bool operator()(const T* tb, const T* qb, T* residual) const {
    const Eigen::Matrix<T, 3, 1> pt = p_wt.template cast<T>();
    const Eigen::Quaternion<T> qt = q_wt.template cast<T>();
    internal::TagError(tb, qb, pt.data(), qt.coeffs().data(), data.p_bc, data.q_bc, data.p_ct,
                       data.q_ct, data.sqrt_info, residual);
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Isometry3d& T_base_cam,
                                     const Eigen::Isometry3d& T_cam_tag,
                                     const Matrix6d& information,
                                     const Eigen::Isometry3d& T_world_tag) {
    return new ceres::AutoDiffCostFunction<KnownTagFactor, 6, 3, 4>(
        new KnownTagFactor(TagObservationData(T_base_cam, T_cam_tag, information), T_world_tag));
  }

  const TagObservationData data;
  const Eigen::Vector3d p_wt;
  const Eigen::Quaterniond q_wt;
};

// Unknown tag: parameters (t_world_base, q_world_base, t_world_tag, q_world_tag).
struct TagLandmarkFactor {
  explicit TagLandmarkFactor(const TagObservationData& d) : data(d) {}

  template <typename T>
  bool operator()(const T* tb, const T* qb, const T* tt, const T* qt, T* residual) const {
    internal::TagError(tb, qb, tt, qt, data.p_bc, data.q_bc, data.p_ct, data.q_ct, data.sqrt_info,
                       residual);
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Isometry3d& T_base_cam,
                                     const Eigen::Isometry3d& T_cam_tag,
                                     const Matrix6d& information) {
    return new ceres::AutoDiffCostFunction<TagLandmarkFactor, 6, 3, 4, 3, 4>(
        new TagLandmarkFactor(TagObservationData(T_base_cam, T_cam_tag, information)));
  }

  const TagObservationData data;
};

struct RangeBearingFactor {
  RangeBearingFactor(const Eigen::Vector2d& landmark_xy, double range_m, double bearing_rad,
                     double sigma_range_m, double sigma_bearing_rad)
      : l(landmark_xy),
        range(range_m),
        bearing(bearing_rad),
        inv_sr(1.0 / sigma_range_m),
        inv_sb(1.0 / sigma_bearing_rad) {}

  template <typename T>
  bool operator()(const T* t, const T* qv, T* residual) const {
    Eigen::Map<const Eigen::Quaternion<T>> q(qv);
    const Eigen::Matrix<T, 3, 1> d(T(l.x()) - t[0], T(l.y()) - t[1], T(0));
    const Eigen::Matrix<T, 3, 1> p = q.conjugate() * d;
    using std::atan2;
    using std::cos;
    using std::sin;
    using std::sqrt;
    const T r = sqrt(p.x() * p.x() + p.y() * p.y() + T(1e-12));
    const T db = atan2(p.y(), p.x()) - T(bearing);
    residual[0] = (r - T(range)) * T(inv_sr);
    residual[1] = atan2(sin(db), cos(db)) * T(inv_sb);
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Vector2d& landmark_xy, double range_m,
                                     double bearing_rad, double sigma_range_m,
                                     double sigma_bearing_rad) {
    return new ceres::AutoDiffCostFunction<RangeBearingFactor, 2, 3, 4>(new RangeBearingFactor(
        landmark_xy, range_m, bearing_rad, sigma_range_m, sigma_bearing_rad));
  }

  const Eigen::Vector2d l;
  const double range, bearing, inv_sr, inv_sb;
};

}  // namespace tofslam::backend
