// The error of each step between consecutive matched poses, split into along-track, lateral and
// heading parts, with their bias (mean) and spread over the steps: a drift splits into a bias
// that repeats on every step (a scale or heading error of the odometry) and noise that
// random-walks (its steps uncorrelated, lag-1 autocorrelation near 0). ATE and RPE mix the two.
#pragma once

#include <string>
#include <vector>

#include "sensors/io/tum_io.h"

namespace tofslam::eval {

struct StepErrorOptions {
  double max_dt_s = 0.02;  // association, as TrajectoryErrorOptions::max_dt_s
  // Only steps whose ground-truth rotation is at most this (degrees): 1 keeps the straights of a
  // driven path; 180 keeps every step.
  double max_turn_deg = 180.0;
  std::string Validate() const;  // "" when valid
};

// Per step i -> i+1 (matched estimate poses in stamp order), the error of the estimated motion
// E = (Q_i^-1 Q_i+1)^-1 (P_i^-1 P_i+1) (Q ground truth, P estimate; no alignment needed), its
// translation in the ground truth's frame at i: along = along the ground-truth step, lateral =
// the rest; heading = the rotation of E about the ground truth's world z axis, in degrees.
struct StepErrors {
  size_t steps = 0;  // 0 when fewer than 2 steps were kept
  std::string failure;
  double step_length_mean_m = 0.0;
  double along_bias_m = 0.0, along_std_m = 0.0;
  double along_bias_fraction = 0.0;  // sum of along errors / sum of step lengths (a scale error)
  double lateral_rms_m = 0.0;
  double heading_bias_deg = 0.0, heading_std_deg = 0.0;
  double heading_lag1_autocorrelation = 0.0;  // of consecutive kept steps' heading errors
  std::vector<double> stamps, along_m, lateral_m, heading_deg;  // per kept step (its start stamp)

  // "key value" lines: steps, step_length_mean_m, step_along_bias_m, step_along_std_m,
  // step_along_bias_fraction, step_lateral_rms_m, step_heading_bias_deg, step_heading_std_deg,
  // step_heading_lag1_autocorrelation.
  std::string Summary() const;
};

StepErrors EvaluateSteps(const std::vector<StampedPose>& gt, const std::vector<StampedPose>& est,
                         const StepErrorOptions& options);

}  // namespace tofslam::eval
