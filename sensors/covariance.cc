#include "sensors/covariance.h"

#include <Eigen/Eigenvalues>

namespace tofslam {

Matrix6d RegularizedInverse(const Matrix6d& m, double min_eigenvalue) {
  Eigen::SelfAdjointEigenSolver<Matrix6d> es(0.5 * (m + m.transpose()));
  const Vector6d inv = es.eigenvalues().cwiseMax(min_eigenvalue).cwiseInverse();
  return es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose();
}

Matrix6d InformationCamToBase(const Matrix6d& info_cam, const Eigen::Isometry3d& T_base_cam) {
  const Matrix6d Ad_inv = AdjointSE3(T_base_cam.inverse());
  return Ad_inv.transpose() * info_cam * Ad_inv;
}

Matrix6d DiagonalCovariance(double sigma_m, double sigma_rad) {
  Vector6d d;
  d << Eigen::Vector3d::Constant(sigma_m * sigma_m),
      Eigen::Vector3d::Constant(sigma_rad * sigma_rad);
  return d.asDiagonal();
}

}  // namespace tofslam
