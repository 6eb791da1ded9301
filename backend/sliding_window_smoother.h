// The Ceres fixed-lag smoother ("window"): the poses of the last N keyframes are variables,
// linked by odometry and ICP relative-pose factors, anchored by landmark factors (known tags,
// unknown tags as landmark variables, range-bearing point landmarks) and a soft planar prior.
// When the window is full the oldest keyframe is marginalized (Schur complement into a linear
// prior, backend/marginalization.h) and finalized. Unknown-tag landmarks are never dropped: they
// stay variables, tied to the window through the marginalization prior, so re-observing one long
// after it left the window pulls the trajectory back (loop closure through landmarks).
// No Ceres type in this header (pimpl).
#pragma once

#include <map>
#include <memory>

#include "backend/estimator.h"

namespace tofslam::backend {

class SlidingWindowSmoother : public Estimator {
 public:
  explicit SlidingWindowSmoother(const EstimatorOptions& options);
  ~SlidingWindowSmoother() override;

  std::string Name() const override { return "window"; }
  void AddKeyframe(const KeyframeMeasurements& m) override;
  Eigen::Isometry3d LatestPose() const override;
  std::map<int64_t, Eigen::Isometry3d> Poses() const override;
  std::vector<FinalizedKeyframe> TakeFinalized() override;
  void Finish() override;
  EstimatorStats Stats() const override;
  std::vector<OdometryFault> TakeOdometryFaults() override;
  // Moves the window's poses, its unknown-tag landmarks and its marginalization prior
  // (linearization point and Jacobian) rigidly by T_worldnew_worldold.
  bool ApplyCorrection(const Eigen::Isometry3d& T_worldnew_worldold) override;

  // Estimated poses T_world_tag of the tags that are not in the landmark map.
  std::map<int, Eigen::Isometry3d> TagLandmarks() const;

  // Batch use (OptimizeKeyframeGraph): with `window_size` <= 0 nothing is ever marginalized.
  // Adds a keyframe at the given initial pose without gating and without solving.
  void AddKeyframeUnsolved(const KeyframeMeasurements& m,
                           const Eigen::Isometry3d& T_world_base_guess);
  // Solves the current problem; returns the final cost (½ Σ ρ(|r|²)).
  double Solve(int max_iterations, double max_time_s);
  // Removes landmark factors whose whitened chi2 at the current estimate exceeds the gates;
  // returns how many were removed (counted as "landmark_chi2" / "range_bearing_chi2").
  int RemoveLandmarkOutliers();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tofslam::backend
