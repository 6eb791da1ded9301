// The wheels' calibration offsets (steering zero, wheel-radius scale, right/left ratio) estimated
// in the frontend from ICP against the wheels, in ICP's observed directions only. ICP starts from
// the calibrated wheel motion and keeps it along its blind directions (a corridor's length); from
// the nominal wheel motion, its information there echoed the nominal scale into the estimators.
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "frontend/odometry_model.h"
#include "sensors/geometry.h"

namespace tofslam::frontend {

// Each keyframe's evidence (OdometryIncrement's convention T_true = T_a_b Exp(J c), c ~ N(0, I)):
//   r = Log(T_odo⁻¹ T_icp) ≈ J c + e,   Cov(e) = Σ_odo|c + Λ'⁻¹,
// where Σ_odo|c = Σ_odo − J Jᵀ and Λ' is ICP's information with its degenerate directions D
// marginalized out (Λ' = Λ − Λ D (Dᵀ Λ D)⁻¹ Dᵀ Λ): there T_icp repeats the guess and says
// nothing. The weight (Σ_odo|c + Λ'⁻¹)⁻¹ = (Λ' Σ_odo|c + I)⁻¹ Λ' stays finite for a singular Λ'.
// The offsets are the MAP estimate of all keyframes so far (normal equations, prior N(0, I)).
class OdometryCalibrationTracker {
 public:
  // T_icp and icp_information in frame b of the increment; degenerate: unit directions there.
  void Add(const OdometryIncrement& odo, const Eigen::Isometry3d& T_icp,
           const Matrix6d& icp_information, const std::vector<Vector6d>& degenerate);
  const Eigen::Vector3d& offsets() const { return offsets_; }  // c, in prior sigmas
  int increments() const { return increments_; }
  // The increment with the estimated offsets applied: T_a_b Exp(J c).
  Eigen::Isometry3d Calibrated(const OdometryIncrement& odo) const;

 private:
  Eigen::Matrix3d normal_matrix_ = Eigen::Matrix3d::Identity();  // prior N(0, I)
  Eigen::Vector3d normal_vector_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d offsets_ = Eigen::Vector3d::Zero();
  int increments_ = 0;
};

// Λ with the directions D (columns, any scale) marginalized out: Λ − Λ D (Dᵀ Λ D)⁻¹ Dᵀ Λ.
Matrix6d InformationWithout(const Matrix6d& information, const std::vector<Vector6d>& directions);

}  // namespace tofslam::frontend
