#include "apps/pipeline/frontend_pose_tracker.h"

#include <limits>

namespace tofslam::pipeline {

void FrontendPoseTracker::AddKeyframe(const Eigen::Isometry3d& T_kf_frame,
                                      const std::vector<LandmarkObservation>& observations,
                                      const LandmarkMap& map) {
  T_world_base_ = T_world_base_ * T_kf_frame;
  // The nearest known tag gives the most accurate absolute fix (errors grow with distance).
  const LandmarkObservation* best = nullptr;
  double best_range = std::numeric_limits<double>::infinity();
  for (const LandmarkObservation& o : observations) {
    if (map.tags.count(o.tag_id) == 0) continue;
    const double range = o.T_cam_tag.translation().norm();
    if (range < best_range) {
      best_range = range;
      best = &o;
    }
  }
  if (!best) return;
  // Eq. 6: T_world_base = T_world_tag * (T_base_cam * T_cam_tag)^-1.
  T_world_base_ =
      map.tags.at(best->tag_id).T_world_tag * (T_base_cam_ * best->T_cam_tag).inverse();
}

}  // namespace tofslam::pipeline
