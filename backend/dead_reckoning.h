// Dead reckoning behind the Estimator interface: "odometry" chains the wheel odometry (ICP when a
// keyframe has no odometry), "icp" chains ICP (odometry when ICP is absent). Landmarks are only
// used to place the first keyframe (eq. (6)) when no initial pose is given. Every keyframe is final
// at once: nothing is revised later.
#pragma once

#include "backend/estimator.h"

namespace tofslam::backend {

class DeadReckoning : public Estimator {
 public:
  enum class Primary { kOdometry, kIcp };
  DeadReckoning(Primary primary, const EstimatorOptions& options);

  std::string Name() const override { return primary_ == Primary::kOdometry ? "odometry" : "icp"; }
  void AddKeyframe(const KeyframeMeasurements& m) override;
  Eigen::Isometry3d LatestPose() const override { return T_world_base_; }
  std::map<int64_t, Eigen::Isometry3d> Poses() const override { return poses_; }
  std::vector<FinalizedKeyframe> TakeFinalized() override;
  void Finish() override {}
  EstimatorStats Stats() const override { return stats_; }

 private:
  Primary primary_;
  EstimatorOptions options_;
  bool initialized_ = false;
  Eigen::Isometry3d T_world_base_ = Eigen::Isometry3d::Identity();
  std::map<int64_t, Eigen::Isometry3d> poses_;
  std::vector<FinalizedKeyframe> pending_;
  EstimatorStats stats_;
};

// The pose of the first keyframe: the given initial pose, else the first known-tag fix (eq. (6))
// in the keyframe, else identity. *from_landmark tells whether a landmark fix was used.
Eigen::Isometry3d InitialPose(const EstimatorOptions& options, const KeyframeMeasurements& first,
                              bool* from_landmark);

}  // namespace tofslam::backend
