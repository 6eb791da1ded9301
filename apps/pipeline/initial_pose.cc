#include "apps/pipeline/initial_pose.h"

namespace tofslam::pipeline {

std::optional<Eigen::Isometry3d> InitialPoseFromGroundTruth(const std::vector<StampedPose>& gt,
                                                            const RunConfig& run,
                                                            double first_depth_stamp) {
  constexpr double kMarginS = 0.05;
  if (gt.empty() || first_depth_stamp < gt.front().stamp - kMarginS ||
      first_depth_stamp > gt.back().stamp + kMarginS) {
    return std::nullopt;
  }
  const Eigen::Isometry3d T_gt_base = run.groundtruth_frame == GroundTruthFrame::kCamera
                                          ? run.T_base_cam.inverse()
                                          : Eigen::Isometry3d::Identity();
  return PoseAtStamp(gt, first_depth_stamp) * T_gt_base;
}

}  // namespace tofslam::pipeline
