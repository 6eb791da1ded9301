// The global keyframe graph beside the sliding window: every keyframe stays a variable with its
// odometry, ICP and landmark factors (the window's factors and noise models, nothing
// marginalized), plus loop-closure factors with switchable constraints
// (backend/loop_closure_factors.h). It is solved when a closure arrives; the pipeline then moves
// the window onto the corrected poses and builds the map from them. No Ceres type here (pimpl).
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "backend/estimator.h"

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
  std::string Validate() const;  // "" when valid, else "field: problem"
};

// A loop closure between two keyframes' base frames: T_a_b maps points of keyframe b's base
// frame into keyframe a's; information in b's tangent ([δp, δθ]).
struct LoopConstraint {
  int64_t keyframe_a = 0;
  int64_t keyframe_b = 0;
  Eigen::Isometry3d T_a_b = Eigen::Isometry3d::Identity();
  Matrix6d information = Matrix6d::Identity();
};

struct GlobalSolveSummary {
  bool solved = false;
  double solve_ms = 0.0;
  double initial_cost = 0.0, final_cost = 0.0;
  int iterations = 0;
  int landmark_outliers_removed = 0;
  std::vector<double> switches;  // per loop constraint, in the order added
};

class GlobalKeyframeGraph {
 public:
  // `options` as for CreateEstimator (T_base_cam, landmarks, initial pose, window noise models).
  GlobalKeyframeGraph(const EstimatorOptions& options, const GlobalGraphConfig& config);
  ~GlobalKeyframeGraph();

  // In stamp order; the guess is the caller's current estimate (the window's) of this keyframe,
  // moved by the corrections made so far.
  void AddKeyframe(const KeyframeMeasurements& m, const Eigen::Isometry3d& T_world_base_guess);
  bool HasKeyframe(int64_t id) const;
  // Both keyframes must have been added; returns the constraint's index.
  int AddLoop(const LoopConstraint& loop);
  GlobalSolveSummary Optimize();

  std::map<int64_t, Eigen::Isometry3d> Poses() const;
  Eigen::Isometry3d Pose(int64_t id) const;  // identity when unknown
  const std::vector<LoopConstraint>& loops() const;
  std::vector<double> Switches() const;
  int num_keyframes() const;
  int num_solves() const;
  EstimatorStats Stats() const;  // factor counts, solve times

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tofslam::backend
