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
#include "backend/global_graph_config.h"

namespace tofslam::backend {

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
  // The wheel increments into keyframes after_keyframe+1 .. through_keyframe lose weight
  // (GlobalGraphConfig::odometry_fault_variance_factor); returns how many were changed.
  int MarkOdometryFault(const OdometryFault& fault);
  // With the config's budget (max_iterations, max_solve_time_s, landmark_outlier_rounds) ...
  GlobalSolveSummary Optimize();
  // ... or with another (slam_offline --final-batch: solved to convergence).
  struct Budget {
    int max_iterations = 50;
    double max_solve_time_s = 5.0;
    int landmark_outlier_rounds = 1;
  };
  GlobalSolveSummary Optimize(const Budget& budget);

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
