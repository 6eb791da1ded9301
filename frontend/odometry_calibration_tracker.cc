#include "frontend/odometry_calibration_tracker.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>

namespace tofslam::frontend {

Matrix6d InformationWithout(const Matrix6d& information, const std::vector<Vector6d>& directions) {
  if (directions.empty()) return information;
  Eigen::Matrix<double, 6, Eigen::Dynamic> D(6, static_cast<int>(directions.size()));
  for (size_t k = 0; k < directions.size(); ++k) D.col(static_cast<int>(k)) = directions[k];
  const Eigen::MatrixXd LD = information * D;
  const Eigen::MatrixXd DLD = D.transpose() * LD;
  // A direction without any information (Dᵀ Λ D singular) has nothing to take out: pseudo-inverse.
  const Eigen::MatrixXd reduced =
      information - LD * DLD.completeOrthogonalDecomposition().pseudoInverse() * LD.transpose();
  return 0.5 * (reduced + reduced.transpose());
}

void OdometryCalibrationTracker::Add(const OdometryIncrement& odo, const Eigen::Isometry3d& T_icp,
                                     const Matrix6d& icp_information,
                                     const std::vector<Vector6d>& degenerate) {
  if (!odo.ok) return;
  const Eigen::Matrix<double, 6, 3>& J = odo.calibration_jacobian;
  if (J.isZero(0.0)) return;  // no offsets modelled
  const Matrix6d observed = InformationWithout(icp_information, degenerate);
  const Matrix6d cov_given_c = odo.covariance - J * J.transpose();
  const Matrix6d W_raw = (observed * cov_given_c + Matrix6d::Identity()).lu().solve(observed);
  const Matrix6d W = 0.5 * (W_raw + W_raw.transpose());
  const Vector6d r = LogSE3(odo.T_a_b.inverse() * T_icp);
  if (!W.allFinite() || !r.allFinite()) return;
  normal_matrix_ += J.transpose() * W * J;
  normal_vector_ += J.transpose() * W * r;
  offsets_ = normal_matrix_.ldlt().solve(normal_vector_);
  ++increments_;
}

Eigen::Isometry3d OdometryCalibrationTracker::Calibrated(const OdometryIncrement& odo) const {
  return odo.T_a_b * ExpSE3(odo.calibration_jacobian * offsets_);
}

}  // namespace tofslam::frontend
