#include "backend/relative_pose_cost.h"

namespace tofslam::backend {

namespace {

using RowMajor6x3 = Eigen::Matrix<double, 6, 3, Eigen::RowMajor>;

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

// p ⊗ q = L(p) q = R(q) p for quaternions as (x y z w) 4-vectors (Hamilton product, as Eigen).
Eigen::Matrix4d LeftMatrix(const Eigen::Quaterniond& p) {
  Eigen::Matrix4d L;
  L.topLeftCorner<3, 3>() = p.w() * Eigen::Matrix3d::Identity() + Skew(p.vec());
  L.topRightCorner<3, 1>() = p.vec();
  L.bottomLeftCorner<1, 3>() = -p.vec().transpose();
  L(3, 3) = p.w();
  return L;
}
Eigen::Matrix4d RightMatrix(const Eigen::Quaterniond& q) {
  Eigen::Matrix4d R;
  R.topLeftCorner<3, 3>() = q.w() * Eigen::Matrix3d::Identity() - Skew(q.vec());
  R.topRightCorner<3, 1>() = q.vec();
  R.bottomLeftCorner<1, 3>() = -q.vec().transpose();
  R(3, 3) = q.w();
  return R;
}

// The unwhitened error's Jacobians de/d(t_a, q_a, t_b, q_b). Eigen rotates x by q as the
// polynomial x + 2w (v × x) + 2 v × (v × x), so q_a^-1 (w, -v) maps d = t_b - t_a by
// M = I - 2w [v]x + 2 [v]x^2, with dM d/dw = -2 v × d and dM d/dv = 2w [d]x + 2((v·d) I + v d^T
// - 2 d v^T). The rotation error 2 vec(q_m^-1 ⊗ q_a^-1 ⊗ q_b) is linear in q_a and in q_b.
struct ErrorJacobians {
  Eigen::Matrix<double, 6, 3> t_a, t_b;
  Eigen::Matrix<double, 6, 4> q_a, q_b;
};
ErrorJacobians RelativePoseErrorJacobians(const Eigen::Matrix3d& R_m_inv,
                                          const Eigen::Matrix4d& L_m_inv, const double* ta,
                                          const double* qa, const double* tb, const double* qb) {
  const Eigen::Map<const Eigen::Vector3d> p_a(ta), p_b(tb);
  const Eigen::Map<const Eigen::Quaterniond> q_a(qa), q_b(qb);
  const Eigen::Vector3d d = p_b - p_a, v = q_a.vec();
  const double w = q_a.w();
  const Eigen::Matrix3d S = Skew(v);
  const Eigen::Matrix3d M = Eigen::Matrix3d::Identity() - 2.0 * w * S + 2.0 * S * S;
  ErrorJacobians J;
  J.t_b.setZero();
  J.t_b.topRows<3>() = R_m_inv * M;
  J.t_a = -J.t_b;
  J.q_a.setZero();
  J.q_a.topLeftCorner<3, 3>() =
      R_m_inv * (2.0 * w * Skew(d) + 2.0 * (v.dot(d) * Eigen::Matrix3d::Identity() +
                                            v * d.transpose() - 2.0 * d * v.transpose()));
  J.q_a.topRightCorner<3, 1>() = R_m_inv * (-2.0 * v.cross(d));
  // Rotation rows: dq = L(q_m^-1) R(q_b) C q_a = L(q_m^-1 ⊗ q_a^-1) q_b, C = diag(-1 -1 -1 1).
  Eigen::Matrix4d dq_dqa = L_m_inv * RightMatrix(q_b);
  dq_dqa.leftCols<3>() *= -1.0;
  J.q_a.bottomRows<3>() = 2.0 * dq_dqa.topRows<3>();
  const Eigen::Quaterniond m_inv_a_inv(L_m_inv * q_a.conjugate().coeffs());
  J.q_b.setZero();
  J.q_b.bottomRows<3>() = 2.0 * LeftMatrix(m_inv_a_inv).topRows<3>();
  return J;
}

template <int Cols>
void Store(const Matrix6d& sqrt_info, const Eigen::Matrix<double, 6, Cols>& J_e, double* out) {
  if (out == nullptr) return;
  Eigen::Map<Eigen::Matrix<double, 6, Cols, Eigen::RowMajor>> J(out);
  J = sqrt_info * J_e;
}

}  // namespace

RelativePoseCost::RelativePoseCost(const Eigen::Isometry3d& T_a_b, const Matrix6d& sqrt_information)
    : factor_(T_a_b, sqrt_information),
      R_ab_meas_inv_(factor_.q_ab.conjugate().toRotationMatrix()),
      L_q_ab_meas_inv_(LeftMatrix(factor_.q_ab.conjugate())) {}

bool RelativePoseCost::Evaluate(double const* const* parameters, double* residuals,
                                double** jacobians) const {
  const double *ta = parameters[0], *qa = parameters[1], *tb = parameters[2], *qb = parameters[3];
  factor_(ta, qa, tb, qb, residuals);  // the functor's own arithmetic: the same residuals
  if (jacobians == nullptr) return true;
  const ErrorJacobians J =
      RelativePoseErrorJacobians(R_ab_meas_inv_, L_q_ab_meas_inv_, ta, qa, tb, qb);
  Store<3>(factor_.sqrt_info, J.t_a, jacobians[0]);
  Store<4>(factor_.sqrt_info, J.q_a, jacobians[1]);
  Store<3>(factor_.sqrt_info, J.t_b, jacobians[2]);
  Store<4>(factor_.sqrt_info, J.q_b, jacobians[3]);
  return true;
}

CalibratedOdometryCost::CalibratedOdometryCost(
    const Eigen::Isometry3d& T_a_b, const Matrix6d& sqrt_information,
    const Eigen::Matrix<double, 6, 3>& calibration_jacobian)
    : relative_(T_a_b, sqrt_information), sqrt_info_G_(sqrt_information * calibration_jacobian) {}

bool CalibratedOdometryCost::Evaluate(double const* const* parameters, double* residuals,
                                      double** jacobians) const {
  if (!relative_.Evaluate(parameters, residuals, jacobians)) return false;
  Eigen::Map<Vector6d> r(residuals);
  r -= sqrt_info_G_ * Eigen::Map<const Eigen::Vector3d>(parameters[4]);
  if (jacobians != nullptr && jacobians[4] != nullptr) {
    Eigen::Map<RowMajor6x3> J_c(jacobians[4]);
    J_c = -sqrt_info_G_;
  }
  return true;
}

ceres::CostFunction* RelativePoseFactor::Create(const Eigen::Isometry3d& T_a_b,
                                                const Matrix6d& information) {
  return new RelativePoseCost(T_a_b, SqrtInformation(information));
}

ceres::CostFunction* CalibratedOdometryFactor::Create(
    const Eigen::Isometry3d& T_a_b, const Matrix6d& information,
    const Eigen::Matrix<double, 6, 3>& calibration_jacobian) {
  return new CalibratedOdometryCost(T_a_b, SqrtInformation(information), calibration_jacobian);
}

}  // namespace tofslam::backend
