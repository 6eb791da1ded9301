#include "backend/measurement_models.h"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace tofslam::backend {

Matrix6d SqrtInformation(const Matrix6d& information) {
  const Matrix6d sym = 0.5 * (information + information.transpose());
  Eigen::SelfAdjointEigenSolver<Matrix6d> eig(sym);
  const Vector6d s = eig.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  return s.asDiagonal() * eig.eigenvectors().transpose();
}

Matrix6d BasePoseFromTagCovariance(const Eigen::Isometry3d& T_base_cam,
                                   const Eigen::Isometry3d& T_cam_tag,
                                   const Matrix6d& tag_covariance) {
  const Matrix6d Ad = AdjointSE3(T_base_cam * T_cam_tag);
  return Ad * tag_covariance * Ad.transpose();
}

Eigen::Matrix3d PlanarBlock(const Matrix6d& covariance) {
  const int idx[3] = {0, 1, 5};
  Eigen::Matrix3d out;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out(r, c) = covariance(idx[r], idx[c]);
  return out;
}

Eigen::Vector3d PlanarCompose(const Eigen::Vector3d& a, const Eigen::Vector3d& u) {
  const double c = std::cos(a.z()), s = std::sin(a.z());
  return {a.x() + c * u.x() - s * u.y(), a.y() + s * u.x() + c * u.y(), WrapAngle(a.z() + u.z())};
}

Eigen::Vector3d PlanarBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double c = std::cos(a.z()), s = std::sin(a.z());
  const double dx = b.x() - a.x(), dy = b.y() - a.y();
  return {c * dx + s * dy, -s * dx + c * dy, WrapAngle(b.z() - a.z())};
}

}  // namespace tofslam::backend
