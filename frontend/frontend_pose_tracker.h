// The frontend's own estimate of where the robot is, used only to decide which work is worth
// doing (is a known tag in view?), never as a measurement. It chains the keyframe-to-keyframe
// motion the frontend measured (ICP, else odometry) and snaps to the absolute pose of the nearest
// known tag whenever one is observed (the correction of eqs. 4-6 of the paper,
// T_world_base = T_world_tag * (T_base_cam * T_cam_tag)^-1).
//
// Its uncertainty grows with the motion's covariance and resets at a tag fix, so after a long
// stretch without tags (or without depth frames) the visibility test looks wider.
// It depends on nothing but the measurements, so every estimator (kf, window, odometry, icp) is
// handed exactly the same measurements: the comparison in slam_benchmark stays fair.
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "sensors/geometry.h"
#include "sensors/landmark_map.h"
#include "sensors/measurements.h"

namespace tofslam::frontend {

class FrontendPoseTracker {
 public:
  FrontendPoseTracker(const Eigen::Isometry3d& T_world_base_initial,
                      const Eigen::Isometry3d& T_base_cam)
      : T_world_base_(T_world_base_initial), T_base_cam_(T_base_cam) {}

  // The pose of a frame at T_kf_frame (base frames) from the last keyframe.
  Eigen::Isometry3d Predict(const Eigen::Isometry3d& T_kf_frame) const {
    return T_world_base_ * T_kf_frame;
  }
  // A new keyframe at T_kf_frame from the last one (covariance of that motion in the new
  // keyframe's frame, tangent [dp, dtheta]), with the tags it observed.
  void AddKeyframe(const Eigen::Isometry3d& T_kf_frame, const Matrix6d& covariance_kf_frame,
                   const std::vector<LandmarkObservation>& observations, const LandmarkMap& map);
  const Eigen::Isometry3d& T_world_base() const { return T_world_base_; }
  // 1-sigma uncertainty of the last keyframe's pose since the last tag fix: horizontal position
  // (largest axis) and heading. The visibility test widens its margins by these.
  double position_sigma_m() const;
  double heading_sigma_rad() const;

 private:
  Eigen::Isometry3d T_world_base_;  // of the last keyframe
  Eigen::Isometry3d T_base_cam_;
  Matrix6d covariance_ = Matrix6d::Zero();  // of T_world_base_, right perturbation
};

}  // namespace tofslam::frontend
