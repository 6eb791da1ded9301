// Odometry from reported poses (nav_msgs/Odometry, a run's odometry_increments.txt): the motion
// between any two stamps is the change of the interpolated pose (geodesic between readings, which
// for a constant-curvature arc equals the wheel model's exact arc), and its covariance adds the
// readings' increment covariances as wheel_odometry.h adds its intervals:
//   Sigma <- Ad(dT^-1) Sigma Ad(dT^-1)^T + f Sigma_k   (f: the part of reading k's interval used).
// A reading without covariance gets a random walk in distance travelled and angle turned,
//   var_t = k_t^2 |d|,  var_r = k_rm^2 |d| + k_rr^2 |phi|,
// rate independent (splitting an interval splits the variance), like the wheel model.
#pragma once

#include <deque>
#include <string>

#include "frontend/odometry_model.h"
#include "sensors/measurements.h"

namespace tofslam::frontend {

struct PoseOdometryConfig {
  // The random walks of a reading without covariance.
  double translation_noise_m_per_sqrt_m = 0.02;
  double rotation_noise_rad_per_sqrt_m = 0.005;
  double rotation_noise_rad_per_sqrt_rad = 0.02;
  // A wheeled robot's odometry is planar: z, roll and pitch are then held by these fixed sigmas,
  // as for wheel ticks. Off for a 6-DoF odometry (visual, visual-inertial).
  bool planar = true;
  double sigma_z_m = 1e-3;
  double sigma_roll_pitch_rad = 1e-3;
  // Floors, so that a standing robot still has a finite information matrix.
  double sigma_floor_m = 1e-4;
  double sigma_floor_rad = 1e-4;
  std::string Validate() const;
};

class PoseOdometry : public OdometryModel {
 public:
  explicit PoseOdometry(const PoseOdometryConfig& config = {});

  // Stamps must increase strictly and poses be finite; a sample that is not is ignored and
  // counted (never thrown).
  void AddSample(const OdometryPoseSample& sample);
  bool CanIntegrate(double t0, double t1) const override;
  OdometryIncrement Integrate(double t0, double t1) const override;
  void DropBefore(double t) override;

  size_t size() const { return samples_.size(); }
  size_t rejected_samples() const { return rejected_samples_; }

 private:
  OdometryIncrement IntegrateForward(double t0, double t1) const;
  Eigen::Isometry3d PoseAt(size_t i, double t) const;  // interpolated in interval [i, i+1]
  Matrix6d ReadingCovariance(size_t k) const;          // of the increment from k-1 to k

  PoseOdometryConfig config_;
  std::deque<OdometryPoseSample> samples_;
  size_t rejected_samples_ = 0;
};

}  // namespace tofslam::frontend
