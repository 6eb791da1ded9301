// Wheel-encoder odometry (paper section 3: "the localization with the wheel encoder"), for
// differential-drive and Ackermann (car-like, rear-wheel encoders + steering angle) robots.
//
// * Integration between ANY two stamps: the cumulative tick counts are linearly interpolated at
//   both ends, never taken from the nearest sample. The steering angle is constant over a sample
//   interval (the mean of its two samples), so a split interval composes exactly to the whole.
// * Exact arc integration: every sample interval is one circular arc of the base origin (the
//   rear-axle centre), T_k+1 = T_k * Se2(d sin(phi)/phi, d (1 - cos phi)/phi, phi).
// * Noise model (documented choice): each wheel's travelled distance d_w over an interval has
//   variance  sigma_w^2 = noise_fraction^2 * |d_w| * (1 m)   (a random walk in distance: sigma
//   grows with sqrt(distance), noise_fraction metres after 1 m). Because variances add, the
//   covariance does not depend on the encoder rate, and integrating [t0, t2] equals composing
//   [t0, t1] and [t1, t2]. For Ackermann, steering_noise_rad is the white noise of one steering
//   reading (a slowly varying steering error is the calibrated steering offset below): over a
//   sample interval of arc length D it adds the heading variance
//   (steering_noise_rad / (L cos^2 delta))^2 * D^2 -- the first-order effect of a steering error on
//   dphi = d tan(delta) / L -- and over a part d of it the share d / D of that, so a split interval
//   still composes to the whole. This one falls with the encoder rate: readings average out.
// * Covariance: 6x6 in the tangent order of sensors/geometry.h ([dp, dtheta], right
//   perturbation: T_a_b_true = T_a_b * Exp(delta), expressed in frame b), propagated per
//   interval as  Sigma <- Ad(dT^-1) Sigma Ad(dT^-1)^T + J Sigma_wheels J^T.  z, roll and pitch
//   are not observed by wheels; the robot is planar, so they get small fixed sigmas
//   (WheelOdometryConfig) that keep the information matrix finite and the motion planar.
#pragma once

#include <Eigen/Geometry>
#include <deque>
#include <string>

#include "frontend/odometry_model.h"
#include "sensors/calibration.h"
#include "sensors/geometry.h"
#include "sensors/measurements.h"

namespace tofslam::frontend {

struct WheelOdometryConfig {
  double sigma_z_m = 1e-3;             // fixed, the robot drives on a plane
  double sigma_roll_pitch_rad = 1e-3;  // fixed
  // Floors added to x, y, yaw so that a standing robot still has a finite information matrix.
  double sigma_floor_xy_m = 1e-4;
  double sigma_floor_yaw_rad = 1e-4;
  // Systematic calibration errors (constant over a run, unlike the random walks above): the
  // steering angle's zero offset (Ackermann), the common wheel-radius scale (both models) and
  // the right/left radius ratio (differential drive). Their effect on the integrated motion is
  // propagated to first order (the accumulated Jacobian G of the pose w.r.t. each offset,
  // covariance += G diag(sigma^2) G^T), so it grows with distance itself, not with its square
  // root: a long stretch without ICP (dropped depth frames) is then weighted as weakly as it
  // should be. Being correlated along the path, these terms do not compose over split intervals;
  // with all three at 0 (the default here) integration over [t0, t2] equals [t0, t1] + [t1, t2].
  double steering_offset_sigma_rad = 0.0;
  double scale_sigma = 0.0;               // relative, e.g. 0.01 = 1 % of the distance
  double differential_scale_sigma = 0.0;  // relative difference of the right and left radii
  std::string Validate() const;
};

class WheelOdometry : public OdometryModel {
 public:
  using Result = OdometryIncrement;

  explicit WheelOdometry(const WheelParameters& params, const WheelOdometryConfig& config = {});

  // Stamps must increase strictly; a sample that does not is ignored and counted (never thrown).
  void AddSample(const EncoderSample& sample);
  // True when the stored samples bracket [min(t0,t1), max(t0,t1)].
  bool CanIntegrate(double t0, double t1) const override;
  // Motion of the base between t0 and t1 (t1 < t0 gives the inverse motion).
  Result Integrate(double t0, double t1) const override;
  // Forgets samples no longer needed for stamps >= t (keeps the last one at or before t).
  void DropBefore(double t) override;

  size_t size() const { return samples_.size(); }
  size_t rejected_samples() const { return rejected_samples_; }
  const WheelParameters& params() const { return params_; }

 private:
  // Cumulative wheel distances (metres) at stamp t, interpolated in interval i.
  struct State {
    double left_m = 0.0;
    double right_m = 0.0;
  };
  State StateAt(size_t i, double t) const;
  Result IntegrateForward(double t0, double t1) const;
  double SampleArc(size_t i) const;  // arc length of sample interval [i, i + 1], m
  void AddCalibrationAndFloors(const Eigen::Matrix<double, 6, 3>& G, Result* r) const;

  WheelParameters params_;
  WheelOdometryConfig config_;
  std::deque<EncoderSample> samples_;
  size_t rejected_samples_ = 0;
};

}  // namespace tofslam::frontend
