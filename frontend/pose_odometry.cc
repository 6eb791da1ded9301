#include "frontend/pose_odometry.h"

#include <algorithm>
#include <cmath>

namespace tofslam::frontend {

std::string PoseOdometryConfig::Validate() const {
  for (double v : {translation_noise_m_per_sqrt_m, rotation_noise_rad_per_sqrt_m,
                   rotation_noise_rad_per_sqrt_rad, sigma_floor_m, sigma_floor_rad}) {
    if (!(v >= 0) || !std::isfinite(v)) return "noise densities and floors must be >= 0 and finite";
  }
  if (!(sigma_z_m > 0) || !(sigma_roll_pitch_rad > 0)) {
    return "sigma_z_m and sigma_roll_pitch_rad must be positive";
  }
  if (translation_noise_m_per_sqrt_m + sigma_floor_m <= 0 ||
      rotation_noise_rad_per_sqrt_m + rotation_noise_rad_per_sqrt_rad + sigma_floor_rad <= 0) {
    return "the noise model must give a positive variance (a noise density or a floor > 0)";
  }
  return "";
}

PoseOdometry::PoseOdometry(const PoseOdometryConfig& config) : config_(config) {}

void PoseOdometry::AddSample(const OdometryPoseSample& sample) {
  const bool finite = std::isfinite(sample.stamp) && sample.T_odom_base.matrix().allFinite() &&
                      sample.increment_covariance.allFinite();
  if (!finite || (!samples_.empty() && sample.stamp <= samples_.back().stamp)) {
    ++rejected_samples_;
    return;
  }
  samples_.push_back(sample);
}

bool PoseOdometry::CanIntegrate(double t0, double t1) const {
  if (samples_.empty() || !std::isfinite(t0) || !std::isfinite(t1)) return false;
  return samples_.front().stamp <= std::min(t0, t1) && samples_.back().stamp >= std::max(t0, t1);
}

OdometryIncrement PoseOdometry::Integrate(double t0, double t1) const {
  return t1 >= t0 ? IntegrateForward(t0, t1) : Reversed(IntegrateForward(t1, t0));
}

Eigen::Isometry3d PoseOdometry::PoseAt(size_t i, double t) const {
  const OdometryPoseSample& a = samples_[i];
  if (i + 1 >= samples_.size() || t <= a.stamp) return a.T_odom_base;
  const OdometryPoseSample& b = samples_[i + 1];
  // The SE(3) geodesic: constant body twist over the interval (an arc for planar motion).
  const double alpha = (std::min(t, b.stamp) - a.stamp) / (b.stamp - a.stamp);
  return a.T_odom_base * ExpSE3(alpha * LogSE3(a.T_odom_base.inverse() * b.T_odom_base));
}

Matrix6d PoseOdometry::ReadingCovariance(size_t k) const {
  const Matrix6d& given = samples_[k].increment_covariance;
  if (!given.diagonal().isZero(0.0)) return given;
  const Eigen::Isometry3d dT = samples_[k - 1].T_odom_base.inverse() * samples_[k].T_odom_base;
  const double d = TranslationNorm(dT);
  const double phi = RotationAngle(dT);
  const double kt = config_.translation_noise_m_per_sqrt_m;
  const double krm = config_.rotation_noise_rad_per_sqrt_m;
  const double krr = config_.rotation_noise_rad_per_sqrt_rad;
  Vector6d var;
  var.head<3>().setConstant(kt * kt * d);
  var.tail<3>().setConstant(krm * krm * d + krr * krr * phi);
  return var.asDiagonal();
}

// Interval by interval from t0 to t1: the geodesic piece of each reading's interval, its share of
// the reading's covariance, propagated to the end frame (wheel_odometry.h's recursion).
OdometryIncrement PoseOdometry::IntegrateForward(double t0, double t1) const {
  OdometryIncrement r;
  if (samples_.empty())
    r.reason = "no odometry poses";
  else if (!std::isfinite(t0) || !std::isfinite(t1))
    r.reason = "non-finite stamp";
  else if (t0 < samples_.front().stamp)
    r.reason = "t0 before the first odometry pose";
  else if (t1 > samples_.back().stamp)
    r.reason = "t1 after the last odometry pose";
  if (!r.reason.empty()) return r;
  auto it = std::upper_bound(samples_.begin(), samples_.end(), t0,
                             [](double t, const OdometryPoseSample& s) { return t < s.stamp; });
  size_t i = static_cast<size_t>(std::max<std::ptrdiff_t>(0, (it - samples_.begin()) - 1));
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  Matrix6d P = Matrix6d::Zero();
  double t = t0;
  Eigen::Isometry3d pose_start = PoseAt(i, t0);
  while (t < t1 && i + 1 < samples_.size()) {
    const double t_end = std::min(samples_[i + 1].stamp, t1);
    const Eigen::Isometry3d pose_end = PoseAt(i, t_end);
    const Eigen::Isometry3d dT = pose_start.inverse() * pose_end;
    const double share = (t_end - t) / (samples_[i + 1].stamp - samples_[i].stamp);
    const Matrix6d Ad = AdjointSE3(dT.inverse());
    P = Ad * P * Ad.transpose() + share * ReadingCovariance(i + 1);
    T = T * dT;
    r.distance_m += TranslationNorm(dT);
    t = t_end;
    pose_start = pose_end;
    ++i;
  }
  P.diagonal().head<3>().array() += config_.sigma_floor_m * config_.sigma_floor_m;
  P.diagonal().tail<3>().array() += config_.sigma_floor_rad * config_.sigma_floor_rad;
  if (config_.planar) {
    for (int k : {2, 3, 4}) {
      P.row(k).setZero();
      P.col(k).setZero();
    }
    P(2, 2) = config_.sigma_z_m * config_.sigma_z_m;
    P(3, 3) = P(4, 4) = config_.sigma_roll_pitch_rad * config_.sigma_roll_pitch_rad;
  }
  r.T_a_b = T;
  r.covariance = P;
  r.ok = true;
  return r;
}

void PoseOdometry::DropBefore(double t) {
  while (samples_.size() >= 2 && samples_[1].stamp <= t) samples_.pop_front();
}

}  // namespace tofslam::frontend
