// The global keyframe graph's settings (backend/global_keyframe_graph.h): the switchable
// constraints' prior and the solver's budget. Its own file so config readers need no Ceres.
#pragma once

#include <string>

namespace tofslam::backend {

struct GlobalGraphConfig {
  // Switchable constraints: sigma of the prior that holds each switch at 1. Switching a closure
  // off costs 1/sigma² (whitened chi2); a closure stays on when bending the odometry onto it costs
  // less. The paper's 1.0 assumes odometry whose covariance explains its drift; ours is
  // overconfident (biases), and on a drifting circle (test/backend/loop_closure_test.cc) correct
  // closures switched off with sigma 1.0, 0.3 and 0.1 but stayed on with 0.05 and 0.02, while a
  // false one switched off with all of them.
  double switch_prior_sigma = 0.05;
  // A closure whose switch ends below this after a solve is reported as neutralised.
  double switch_off_below = 0.5;
  int max_iterations = 50;
  double max_solve_time_s = 5.0;
  // Landmark factors whose whitened chi2 at the solution exceeds the window's gate are removed
  // and the graph solved again (as the final batch does), up to this many rounds.
  int landmark_outlier_rounds = 1;
  // An odometry fault found by a relocalization (backend/estimator.h, OdometryFault): the wheel
  // increments between the last agreeing landmark and the first disagreeing one keep their
  // direction but their variance grows by this factor (and they no longer inform the wheel
  // calibration), so the landmarks at both ends, which agree with each other, place the
  // keyframes between them instead of the faulty wheels. 0 disables.
  double odometry_fault_variance_factor = 1e4;
  std::string Validate() const;  // "" when valid, else "field: problem"
};

}  // namespace tofslam::backend
