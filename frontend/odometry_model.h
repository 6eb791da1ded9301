// The odometry the keyframe frontend integrates between any two stamps, whatever measures it:
// wheel ticks (wheel_odometry.h) or reported poses (pose_odometry.h).
#pragma once

#include <Eigen/Geometry>
#include <string>

#include "sensors/geometry.h"

namespace tofslam::frontend {

// Motion of the base between two stamps, with its covariance.
struct OdometryIncrement {
  bool ok = false;
  std::string reason;  // why not ok ("no samples", "t0 before first sample", ...)
  Eigen::Isometry3d T_a_b = Eigen::Isometry3d::Identity();  // T_base(t0)_base(t1)
  Matrix6d covariance = Matrix6d::Zero();                   // in frame base(t1)
  // First-order effect of the odometry's calibration offsets, one prior sigma per column (wheel
  // odometry: steering zero, wheel-radius scale, right/left ratio; zero for reported poses):
  // T_true = T_a_b Exp(calibration_jacobian c), c ~ N(0, I). `covariance` includes J Jᵀ.
  Eigen::Matrix<double, 6, 3> calibration_jacobian = Eigen::Matrix<double, 6, 3>::Zero();
  double distance_m = 0.0;  // path length of the base origin (absolute, forward + backward)
};

// The motion from t1 back to t0 given the one from t0 to t1:
// (T Exp(d))^-1 = Exp(-d) T^-1 = T^-1 Exp(-Ad(T) d), so Sigma' = Ad(T) Sigma Ad(T)^T and the
// calibration Jacobian becomes -Ad(T) J.
inline OdometryIncrement Reversed(OdometryIncrement r) {
  if (!r.ok) return r;
  const Matrix6d Ad = AdjointSE3(r.T_a_b);
  r.covariance = Ad * r.covariance * Ad.transpose();
  r.calibration_jacobian = -Ad * r.calibration_jacobian;
  r.T_a_b = r.T_a_b.inverse();
  return r;
}

class OdometryModel {
 public:
  virtual ~OdometryModel() = default;
  // True when the stored samples bracket [min(t0,t1), max(t0,t1)].
  virtual bool CanIntegrate(double t0, double t1) const = 0;
  // Motion of the base between t0 and t1 (t1 < t0 gives the inverse motion).
  virtual OdometryIncrement Integrate(double t0, double t1) const = 0;
  // Forgets samples no longer needed for stamps >= t (keeps the last one at or before t).
  virtual void DropBefore(double t) = 0;
};

}  // namespace tofslam::frontend
