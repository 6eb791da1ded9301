#include "frontend/wheel_odometry.h"

#include <algorithm>
#include <cmath>

#include "sensors/encoder_ticks.h"

namespace tofslam::frontend {

namespace {

// sin(phi)/phi, (1-cos(phi))/phi and their derivatives, with series near 0.
struct ArcTerms {
  double s, ds, c, dc;
};
ArcTerms ArcTermsOf(double phi) {
  ArcTerms a;
  if (std::abs(phi) < 1e-4) {
    const double p2 = phi * phi;
    a.s = 1.0 - p2 / 6.0;
    a.ds = -phi / 3.0;
    a.c = phi / 2.0 - p2 * phi / 24.0;
    a.dc = 0.5 - p2 / 8.0;
  } else {
    const double sn = std::sin(phi), cs = std::cos(phi);
    a.s = sn / phi;
    a.ds = (phi * cs - sn) / (phi * phi);
    a.c = (1.0 - cs) / phi;
    a.dc = (phi * sn - (1.0 - cs)) / (phi * phi);
  }
  return a;
}

// One sample interval's motion: arc length d and heading change phi, their Jacobians w.r.t. the
// noise inputs (left distance, right distance, heading noise) and w.r.t. the systematic offsets
// (steering offset, scale, differential scale), and the heading noise's variance.
struct ArcMotion {
  double d = 0.0, phi = 0.0;
  Eigen::Matrix<double, 2, 3> J_u = Eigen::Matrix<double, 2, 3>::Zero();
  Eigen::Matrix<double, 2, 3> J_bias = Eigen::Matrix<double, 2, 3>::Zero();
  double var_heading = 0.0;
};

// Rear-axle centre on an arc of radius L / tan(delta) (bicycle model, no slip), delta the
// interval's steering angle. A steering reading's white noise (steering_noise_rad) holds for its
// whole sample interval of arc length D: over a part d of it, the heading error
// d sigma / (L cos^2 delta) has the variance (sigma / (L cos^2 delta))^2 d D, linear in d, so that
// the parts of a split interval add up to the whole.
ArcMotion AckermannMotion(double dl, double dr, double delta, double sample_arc_m,
                          const WheelParameters& p) {
  ArcMotion m;
  const double L = p.wheelbase_m;
  m.d = 0.5 * (dl + dr);
  const double tan_d = std::tan(delta);
  m.phi = m.d * tan_d / L;
  m.J_u << 0.5, 0.5, 0.0, 0.5 * tan_d / L, 0.5 * tan_d / L, 1.0;
  const double cos2 = std::cos(delta) * std::cos(delta);
  const double sig = p.steering_noise_rad / (L * cos2);
  m.var_heading = sig * sig * std::abs(m.d) * std::abs(sample_arc_m);
  m.J_bias(1, 0) = m.d / (L * cos2);  // d phi / d steering offset
  return m;
}

// Differential drive: heading from the wheels' difference over the track width.
ArcMotion DifferentialMotion(double dl, double dr, const WheelParameters& p) {
  ArcMotion m;
  const double b = p.track_width_m;
  m.d = 0.5 * (dl + dr);
  m.phi = (dr - dl) / b;
  m.J_u << 0.5, 0.5, 0.0, -1.0 / b, 1.0 / b, 0.0;
  // Right radius (1 + e/2), left (1 - e/2): d grows by e (dr - dl) / 4, phi by e d / b.
  m.J_bias(0, 2) = 0.25 * (dr - dl);
  m.J_bias(1, 2) = m.d / b;
  return m;
}

// The pose, its covariance P (right perturbation at the current end) and the sensitivity G to the
// systematic offsets carried over one interval: T <- T dT, P <- Ad P Ad^T + Q, G <- Ad G + J.
void Propagate(const ArcMotion& m, double dl, double dr, double k2, Eigen::Isometry3d* T,
               Matrix6d* P, Eigen::Matrix<double, 6, 3>* G) {
  Eigen::Matrix<double, 2, 3> J_bias = m.J_bias;
  J_bias(0, 1) = m.d;  // both radii scaled by (1 + s)
  J_bias(1, 1) = m.phi;
  const ArcTerms a = ArcTermsOf(m.phi);
  const Eigen::Isometry3d dT = Se2ToSe3(m.d * a.s, m.d * a.c, m.phi);
  // Planar increment (dx, dy, dphi) as a function of (d, phi), then rotated into the frame
  // of the interval's end (right perturbation of dT).
  Eigen::Matrix<double, 3, 2> J_inc_dphi;
  J_inc_dphi << a.s, m.d * a.ds, a.c, m.d * a.dc, 0.0, 1.0;
  Eigen::Matrix3d R_end_T = Eigen::Matrix3d::Identity();
  R_end_T.topLeftCorner<2, 2>() = Eigen::Rotation2Dd(m.phi).toRotationMatrix().transpose();
  const Eigen::Matrix3d J = R_end_T * J_inc_dphi * m.J_u;  // rows: x, y, yaw (local)
  Eigen::Matrix3d U = Eigen::Matrix3d::Zero();
  U(0, 0) = k2 * std::abs(dl);
  U(1, 1) = k2 * std::abs(dr);
  U(2, 2) = m.var_heading;
  const Eigen::Matrix3d Q3 = J * U * J.transpose();
  Matrix6d Q = Matrix6d::Zero();
  const int idx[3] = {0, 1, 5};  // x, y, yaw in [dp, dtheta]
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) Q(idx[r], idx[c]) = Q3(r, c);
  }
  const Matrix6d Ad = AdjointSE3(dT.inverse());
  *P = Ad * *P * Ad.transpose() + Q;
  const Eigen::Matrix3d Jb = R_end_T * J_inc_dphi * J_bias;
  *G = Ad * *G;
  for (int r = 0; r < 3; ++r) G->row(idx[r]) += Jb.row(r);
  *T = *T * dT;
}

}  // namespace

std::string WheelOdometryConfig::Validate() const {
  if (!(sigma_z_m > 0) || !(sigma_roll_pitch_rad > 0)) {
    return "sigma_z_m and sigma_roll_pitch_rad must be positive";
  }
  if (!(sigma_floor_xy_m >= 0) || !(sigma_floor_yaw_rad >= 0)) return "floors must be >= 0";
  if (!(steering_offset_sigma_rad >= 0) || !(scale_sigma >= 0) ||
      !(differential_scale_sigma >= 0)) {
    return "steering_offset_sigma_rad, scale_sigma and differential_scale_sigma must be >= 0";
  }
  return "";
}

WheelOdometry::WheelOdometry(const WheelParameters& params, const WheelOdometryConfig& config)
    : params_(params), config_(config) {}

void WheelOdometry::AddSample(const EncoderSample& sample) {
  if (!std::isfinite(sample.stamp) ||
      (!samples_.empty() && sample.stamp <= samples_.back().stamp)) {
    ++rejected_samples_;
    return;
  }
  samples_.push_back(sample);
}

bool WheelOdometry::CanIntegrate(double t0, double t1) const {
  if (samples_.empty() || !std::isfinite(t0) || !std::isfinite(t1)) return false;
  return samples_.front().stamp <= std::min(t0, t1) && samples_.back().stamp >= std::max(t0, t1);
}

WheelOdometry::State WheelOdometry::StateAt(size_t i, double t) const {
  // Linear interpolation of the cumulative ticks inside [samples_[i], samples_[i+1]].
  const EncoderSample& a = samples_[i];
  const EncoderSample& b = samples_[std::min(i + 1, samples_.size() - 1)];
  const double dt = b.stamp - a.stamp;
  const double alpha = dt > 0 ? std::clamp((t - a.stamp) / dt, 0.0, 1.0) : 0.0;
  State s;
  // The tick difference as a wrapping 64-bit difference: no signed overflow for any input (the
  // readers unwrap narrower counters and reject impossible jumps before they get here).
  const double left_ticks =
      a.left_ticks + alpha * static_cast<double>(EncoderTickUnwrapper::CounterDelta(
                                 a.left_ticks, b.left_ticks, 64));
  const double right_ticks =
      a.right_ticks + alpha * static_cast<double>(EncoderTickUnwrapper::CounterDelta(
                                  a.right_ticks, b.right_ticks, 64));
  s.left_m = left_ticks * params_.MetresPerTickLeft();
  s.right_m = right_ticks * params_.MetresPerTickRight();
  return s;
}

double WheelOdometry::SampleArc(size_t i) const {
  if (i + 1 >= samples_.size()) return 0.0;
  const State a = StateAt(i, samples_[i].stamp), b = StateAt(i, samples_[i + 1].stamp);
  return 0.5 * ((b.left_m - a.left_m) + (b.right_m - a.right_m));
}

WheelOdometry::Result WheelOdometry::Integrate(double t0, double t1) const {
  return t1 >= t0 ? IntegrateForward(t0, t1) : Reversed(IntegrateForward(t1, t0));
}

WheelOdometry::Result WheelOdometry::IntegrateForward(double t0, double t1) const {
  Result r;
  r.reason = !samples_.empty() ? "" : "no encoder samples";
  if (r.reason.empty() && (!std::isfinite(t0) || !std::isfinite(t1))) r.reason = "non-finite stamp";
  if (r.reason.empty() && t0 < samples_.front().stamp)
    r.reason = "t0 before the first encoder sample";
  if (r.reason.empty() && t1 > samples_.back().stamp) r.reason = "t1 after the last encoder sample";
  if (!r.reason.empty()) return r;
  const double k2 = params_.noise_fraction * params_.noise_fraction;  // m^2 per m

  // Index of the interval containing t0: last sample with stamp <= t0.
  auto it = std::upper_bound(samples_.begin(), samples_.end(), t0,
                             [](double t, const EncoderSample& s) { return t < s.stamp; });
  size_t i = static_cast<size_t>(std::max<std::ptrdiff_t>(0, (it - samples_.begin()) - 1));
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  Matrix6d P = Matrix6d::Zero();
  Eigen::Matrix<double, 6, 3> G = Eigen::Matrix<double, 6, 3>::Zero();
  double t = t0;
  State s0 = StateAt(i, t0);
  while (t < t1) {
    const double t_end = (i + 1 < samples_.size()) ? std::min(samples_[i + 1].stamp, t1) : t1;
    const State s1 = StateAt(i, t_end);
    const double dl = s1.left_m - s0.left_m, dr = s1.right_m - s0.right_m;
    // Ackermann: one steering angle per sample interval (the mean of its two samples), also for
    // a part of an interval, so that integrating a split interval composes exactly to the whole.
    const size_t j = std::min(i + 1, samples_.size() - 1);
    const ArcMotion m =
        params_.model == WheelModelType::kAckermann
            ? AckermannMotion(dl, dr, 0.5 * (samples_[i].steering_rad + samples_[j].steering_rad),
                              SampleArc(i), params_)
            : DifferentialMotion(dl, dr, params_);
    Propagate(m, dl, dr, k2, &T, &P, &G);
    r.distance_m += std::abs(m.d);
    s0 = s1;
    t = t_end;
    if (i + 1 < samples_.size()) ++i;
    if (i + 1 >= samples_.size() && t < t1) break;  // cannot happen: t1 <= last stamp
  }
  r.T_a_b = T;
  r.covariance = P;
  AddCalibrationAndFloors(G, &r);
  r.ok = true;
  return r;
}

// The systematic offsets' part of the covariance (G Sigma G^T, one sigma per offset) and the
// floors; z, roll and pitch (unobserved by the wheels) get their configured sigmas.
void WheelOdometry::AddCalibrationAndFloors(const Eigen::Matrix<double, 6, 3>& G, Result* r) const {
  const Eigen::Vector3d bias_sigma(config_.steering_offset_sigma_rad, config_.scale_sigma,
                                   config_.differential_scale_sigma);
  r->calibration_jacobian = G * bias_sigma.asDiagonal();
  Matrix6d& P = r->covariance;
  P += r->calibration_jacobian * r->calibration_jacobian.transpose();
  const double fxy = config_.sigma_floor_xy_m * config_.sigma_floor_xy_m;
  const double fyaw = config_.sigma_floor_yaw_rad * config_.sigma_floor_yaw_rad;
  P(0, 0) += fxy;
  P(1, 1) += fxy;
  P(5, 5) += fyaw;
  P(2, 2) = config_.sigma_z_m * config_.sigma_z_m;
  P(3, 3) = P(4, 4) = config_.sigma_roll_pitch_rad * config_.sigma_roll_pitch_rad;
}

void WheelOdometry::DropBefore(double t) {
  while (samples_.size() >= 2 && samples_[1].stamp <= t) samples_.pop_front();
}

}  // namespace tofslam::frontend
