// Geometry shared by every stage: SE(3) exp/log, pose interpolation, planar helpers.
//
// Tangent order (used everywhere in tofslam, in every 6-vector and 6x6 matrix):
//   xi = [rho, phi] = [δp (translation, metres), δθ (rotation vector, radians)]   -- translation
//   first.
// Exp(xi) is the SE(3) exponential: R = exp([phi]x), t = V(phi) * rho.
// Perturbations of estimated poses are on the right: T = T_hat * Exp(δ), so a 6x6 covariance or
// information matrix attached to a pose T_a_b is expressed in frame b.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace tofslam {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

// [v]x, the cross-product matrix.
Eigen::Matrix3d Skew(const Eigen::Vector3d& v);

// SO(3) exponential and logarithm (rotation vector <-> rotation matrix), stable near 0 and pi.
Eigen::Matrix3d ExpSO3(const Eigen::Vector3d& phi);
Eigen::Vector3d LogSO3(const Eigen::Matrix3d& R);

// SE(3) exponential and logarithm in the [rho, phi] order above.
Eigen::Isometry3d ExpSE3(const Vector6d& xi);
Vector6d LogSE3(const Eigen::Isometry3d& T);

// Adjoint of T in the [rho, phi] order: Exp(Ad_T xi) = T Exp(xi) T^-1.
Matrix6d AdjointSE3(const Eigen::Isometry3d& T);

// Pose between T0 (alpha = 0) and T1 (alpha = 1): linear translation, slerp rotation.
Eigen::Isometry3d InterpolatePose(const Eigen::Isometry3d& T0, const Eigen::Isometry3d& T1,
                                  double alpha);
// The same at a stamp t between stamps t0 and t1 (alpha clamped to [0, 1]).
Eigen::Isometry3d InterpolatePoseAt(double t0, const Eigen::Isometry3d& T0, double t1,
                                    const Eigen::Isometry3d& T1, double t);

// Yaw (rotation about world z) of a pose, radians in (-pi, pi].
double YawOf(const Eigen::Isometry3d& T);
// Planar pose (x, y in metres, yaw in radians) to SE(3) with z = 0, roll = pitch = 0.
Eigen::Isometry3d Se2ToSe3(double x, double y, double yaw);
Eigen::Isometry3d Se2ToSe3(const Eigen::Vector3d& xy_yaw);
// SE(3) to planar (x, y, yaw), dropping z, roll and pitch.
Eigen::Vector3d Se3ToSe2(const Eigen::Isometry3d& T);

// Angle wrapped to (-pi, pi].
double WrapAngle(double a);

// Rotation angle of T in radians and translation norm in metres.
double RotationAngle(const Eigen::Isometry3d& T);
double TranslationNorm(const Eigen::Isometry3d& T);

// Makes R orthonormal (nearest rotation).
Eigen::Isometry3d Orthonormalized(const Eigen::Isometry3d& T);

}  // namespace tofslam
