#include "backend/dead_reckoning.h"

#include <chrono>

#include "backend/measurement_models.h"

namespace tofslam::backend {

Eigen::Isometry3d InitialPose(const EstimatorOptions& options, const KeyframeMeasurements& first,
                              bool* from_landmark) {
  *from_landmark = false;
  if (options.has_initial_pose) return options.T_world_base_initial;
  for (const LandmarkObservation& obs : first.landmarks) {
    if (const Landmark* tag = options.landmarks.Find(obs.tag_id)) {
      *from_landmark = true;
      return Orthonormalized(BasePoseFromTag(tag->T_world_tag, options.T_base_cam, obs.T_cam_tag));
    }
  }
  return Eigen::Isometry3d::Identity();
}

DeadReckoning::DeadReckoning(Primary primary, const EstimatorOptions& options)
    : primary_(primary), options_(options) {}

void DeadReckoning::AddKeyframe(const KeyframeMeasurements& m) {
  const auto start = std::chrono::steady_clock::now();
  if (!initialized_) {
    bool from_landmark = false;
    T_world_base_ = InitialPose(options_, m, &from_landmark);
    initialized_ = true;
  } else {
    const bool use_odo =
        m.odometry.has_value() && (primary_ == Primary::kOdometry || !m.icp.has_value());
    const bool use_icp = !use_odo && m.icp.has_value();
    if (use_odo) {
      T_world_base_ = T_world_base_ * m.odometry->T_a_b;
      ++stats_.factors["odometry"];
    } else if (use_icp) {
      T_world_base_ = T_world_base_ * m.icp->T_a_b;
      ++stats_.factors["icp"];
    } else {
      ++stats_.rejections["no_relative_measurement"];  // pose held: nothing to chain
    }
    T_world_base_ = Orthonormalized(T_world_base_);
  }
  poses_[m.keyframe_id] = T_world_base_;
  pending_.push_back({m.keyframe_id, m.stamp, T_world_base_});
  stats_.solve_ms.push_back(
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
}

std::vector<FinalizedKeyframe> DeadReckoning::TakeFinalized() {
  std::vector<FinalizedKeyframe> out;
  out.swap(pending_);
  return out;
}

}  // namespace tofslam::backend
