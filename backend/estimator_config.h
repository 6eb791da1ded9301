// Configuration of the estimators (sliding-window smoother and the paper's Kalman filter). Plain
// structs with defaults in code and units in the names; Validate() returns "" when valid, else the
// first problem found ("window.window_size: must be >= 2").
#pragma once

#include <string>

namespace tofslam::backend {

// Robust loss applied to the whitened residual of a factor (YAML: none, huber, cauchy); the scale
// is in units of standard deviations (the whitened residual norm where the loss starts to bend).
enum class RobustLoss { kNone, kHuber, kCauchy };
struct RobustLossConfig {
  RobustLoss type = RobustLoss::kHuber;
  double scale_sigma = 2.0;
  std::string Validate(const std::string& prefix) const;
};

// Relocalization (backend/relocalization.h): a streak of rejected landmark fixes that agree with
// each other re-anchors the estimate instead of being thrown away. Agreement: the fixes, moved to
// the newest keyframe with the estimator's own relative motion, lie within agreement_m and
// agreement_deg of each other (planar).
struct RelocalizationConfig {
  bool enabled = true;
  int min_tags = 2;                  // distinct tags agreeing, or
  int min_keyframes_single_tag = 2;  // one tag agreeing with itself over this many keyframes
  // A single tag re-anchors only this close to the estimate: a larger jump from one tag id is more
  // likely a mis-identified (or moved) tag than a slip or a kidnap (two tags: no limit).
  double single_tag_max_correction_m = 3.0;
  double agreement_m = 0.2;
  double agreement_deg = 5.0;
  double max_age_s = 20.0;  // rejected fixes older than this (before the newest) are forgotten
  // Window only: after a keyframe with no relative measurement at all (a kidnap: encoders and
  // cameras off) the window keeps every keyframe since then, at most this many, until an absolute
  // fix re-anchors them together (0: marginalize as usual).
  int max_lost_keyframes = 60;
  std::string Validate(const std::string& prefix) const;
};

struct WindowConfig {
  int window_size = 10;            // keyframes kept as variables; older ones are marginalized
  int max_iterations = 10;         // Levenberg-Marquardt iterations per update
  double max_solve_time_s = 0.05;  // Ceres time budget per update
  // sparse (SuiteSparse SPARSE_NORMAL_CHOLESKY) or dense (DENSE_NORMAL_CHOLESKY); sparse was
  // faster per 10-keyframe update (docs/experiments.md, "Window linear solver").
  enum class LinearSolver { kSparse, kDense };
  LinearSolver linear_solver = LinearSolver::kSparse;
  RobustLossConfig icp_loss{RobustLoss::kHuber, 2.0};
  RobustLossConfig landmark_loss{RobustLoss::kCauchy, 2.0};
  // chi2 gate of a landmark observation against the prediction (innovation covariance includes the
  // window's marginal covariance of the pose): 6-dof tag poses and 2-dof range-bearing sightings.
  double tag_gate_chi2 = 22.46;            // chi2(6) at 99.9 %
  double range_bearing_gate_chi2 = 13.82;  // chi2(2) at 99.9 %
  // No gate may lock the estimator out: after this many consecutive rejections the next
  // observation is accepted anyway (robust loss still applies) and counted as
  // "landmark_gate_reopened".
  int gate_reopen_after = 4;
  // Soft planar-motion prior on every keyframe (z, roll, pitch); off for 6-DoF platforms.
  bool planar_prior = true;
  double planar_sigma_z_m = 0.02;
  double planar_sigma_tilt_rad = 0.01;
  // Prior on the first keyframe (gauge), when the initial pose is given or defaults to identity.
  double first_pose_sigma_m = 0.001;
  double first_pose_sigma_rad = 0.001;
  // Prior on the first keyframe when it was initialized from a landmark fix (the landmark anchors
  // it).
  double landmark_init_sigma_m = 1.0;
  double landmark_init_sigma_rad = 1.0;
  RelocalizationConfig relocalization;
  // Estimate the odometry's calibration offsets (wheel-radius scale, steering zero, right/left
  // ratio) with the poses, as one error shared by every increment, when the odometry carries
  // their Jacobians (wheel encoders); off: each increment counts them as its own noise. Also
  // used by the global keyframe graph and the Kalman filter (as three more states).
  bool estimate_odometry_calibration = true;
  std::string Validate() const;
};

struct KalmanConfig {
  // Mahalanobis gates (chi2 with 3 dof for the planar tag fix and the ICP displacement, 2 dof for
  // range-bearing).
  double tag_gate_chi2 = 16.27;  // chi2(3) at 99.9 %
  double icp_gate_chi2 = 16.27;
  double range_bearing_gate_chi2 = 13.82;  // chi2(2) at 99.9 %
  // After this many consecutive rejections the next measurement is applied with its covariance
  // inflated so that its chi2 equals the gate (counted as "*_gate_reopened"), so a drifted filter
  // is pulled back instead of rejecting everything for good.
  int gate_reopen_after = 4;
  // Initial covariance when the start pose is given / defaults to identity.
  double initial_sigma_m = 0.001;
  double initial_sigma_rad = 0.001;
  // Regularization of (possibly rank-deficient) information matrices before inversion.
  double min_information_eigenvalue = 1e-9;
  RelocalizationConfig relocalization;
  std::string Validate() const;
};

}  // namespace tofslam::backend
