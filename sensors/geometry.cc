#include "sensors/geometry.h"

#include <cmath>

namespace tofslam {

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

Eigen::Matrix3d ExpSO3(const Eigen::Vector3d& phi) {
  const double theta = phi.norm();
  if (theta < 1e-12) return Eigen::Matrix3d::Identity() + Skew(phi);
  return Eigen::AngleAxisd(theta, phi / theta).toRotationMatrix();
}

Eigen::Vector3d LogSO3(const Eigen::Matrix3d& R) {
  // Through the quaternion: stable near 0 and near pi (atan2 instead of acos).
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1.0;
  const Eigen::Vector3d v = q.vec();
  const double s = v.norm();
  if (s < 1e-12) return 2.0 * v;  // first order: theta ~ 2 s
  const double theta = 2.0 * std::atan2(s, q.w());
  return v * (theta / s);
}

namespace {
// V(phi) = I + (1-cos)/th^2 [phi]x + (th - sin)/th^3 [phi]x^2 and its inverse.
Eigen::Matrix3d LeftJacobianSO3(const Eigen::Vector3d& phi) {
  const double th = phi.norm();
  const Eigen::Matrix3d W = Skew(phi);
  if (th < 1e-6) return Eigen::Matrix3d::Identity() + 0.5 * W + W * W / 6.0;
  const double th2 = th * th;
  return Eigen::Matrix3d::Identity() + (1.0 - std::cos(th)) / th2 * W +
         (th - std::sin(th)) / (th2 * th) * W * W;
}
Eigen::Matrix3d InverseLeftJacobianSO3(const Eigen::Vector3d& phi) {
  const double th = phi.norm();
  const Eigen::Matrix3d W = Skew(phi);
  if (th < 1e-6) return Eigen::Matrix3d::Identity() - 0.5 * W + W * W / 12.0;
  const double half = 0.5 * th;
  const double cot_term = (1.0 - half * std::cos(half) / std::sin(half)) / (th * th);
  return Eigen::Matrix3d::Identity() - 0.5 * W + cot_term * W * W;
}
}  // namespace

Eigen::Isometry3d ExpSE3(const Vector6d& xi) {
  const Eigen::Vector3d rho = xi.head<3>();
  const Eigen::Vector3d phi = xi.tail<3>();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = ExpSO3(phi);
  T.translation() = LeftJacobianSO3(phi) * rho;
  return T;
}

Vector6d LogSE3(const Eigen::Isometry3d& T) {
  Vector6d xi;
  const Eigen::Vector3d phi = LogSO3(T.linear());
  xi.head<3>() = InverseLeftJacobianSO3(phi) * T.translation();
  xi.tail<3>() = phi;
  return xi;
}

Matrix6d AdjointSE3(const Eigen::Isometry3d& T) {
  Matrix6d A = Matrix6d::Zero();
  const Eigen::Matrix3d R = T.linear();
  A.topLeftCorner<3, 3>() = R;
  A.topRightCorner<3, 3>() = Skew(T.translation()) * R;
  A.bottomRightCorner<3, 3>() = R;
  return A;
}

Eigen::Isometry3d InterpolatePose(const Eigen::Isometry3d& T0, const Eigen::Isometry3d& T1,
                                  double alpha) {
  const Eigen::Quaterniond q0(T0.linear());
  const Eigen::Quaterniond q1(T1.linear());
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = q0.slerp(alpha, q1).normalized().toRotationMatrix();
  T.translation() = (1.0 - alpha) * T0.translation() + alpha * T1.translation();
  return T;
}

Eigen::Isometry3d InterpolatePoseAt(double t0, const Eigen::Isometry3d& T0, double t1,
                                    const Eigen::Isometry3d& T1, double t) {
  if (t1 <= t0) return T0;
  double alpha = (t - t0) / (t1 - t0);
  alpha = std::min(1.0, std::max(0.0, alpha));
  return InterpolatePose(T0, T1, alpha);
}

double WrapAngle(double a) {
  a = std::fmod(a + M_PI, 2.0 * M_PI);
  if (a <= 0) a += 2.0 * M_PI;
  return a - M_PI;
}

double YawOf(const Eigen::Isometry3d& T) {
  const Eigen::Matrix3d& R = T.linear();
  return std::atan2(R(1, 0), R(0, 0));
}

Eigen::Isometry3d Se2ToSe3(double x, double y, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, 0.0);
  return T;
}

Eigen::Isometry3d Se2ToSe3(const Eigen::Vector3d& xy_yaw) {
  return Se2ToSe3(xy_yaw.x(), xy_yaw.y(), xy_yaw.z());
}

Eigen::Vector3d Se3ToSe2(const Eigen::Isometry3d& T) {
  return Eigen::Vector3d(T.translation().x(), T.translation().y(), YawOf(T));
}

double RotationAngle(const Eigen::Isometry3d& T) { return LogSO3(T.linear()).norm(); }
double TranslationNorm(const Eigen::Isometry3d& T) { return T.translation().norm(); }

Eigen::Isometry3d Orthonormalized(const Eigen::Isometry3d& T) {
  Eigen::Isometry3d out = T;
  out.linear() = Eigen::Quaterniond(T.linear()).normalized().toRotationMatrix();
  return out;
}

}  // namespace tofslam
