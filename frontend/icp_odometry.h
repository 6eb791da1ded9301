// ICP odometry over a stream of depth frames: each frame is registered against the last keyframe
// (default) or the previous frame, with a constant-velocity initial guess. A keyframe is kept
// until the camera moved or turned enough, or the overlap dropped; registering against it instead
// of the previous frame stops the per-frame errors from adding up while the camera is near it
// (measured in bench/icp_bench.cc and the report).
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <string>

#include "frontend/depth_to_cloud.h"
#include "frontend/icp_registration.h"
#include "frontend/icp_target.h"

namespace tofslam::frontend {

enum class IcpOdometryMode { kFrameToFrame, kFrameToKeyframe };

struct IcpOdometryConfig {
  IcpOdometryMode mode = IcpOdometryMode::kFrameToKeyframe;
  DepthToCloudConfig
      cloud;  // decimation 0: choose it so that the grid is at most max_grid_width_px wide
  int max_grid_width_px = 160;
  IcpConfig icp;
  double keyframe_max_translation_m =
      0.20;                                 // new keyframe when the camera moved more than this ...
  double keyframe_max_rotation_rad = 0.25;  // ... or turned more than this from the keyframe ...
  double keyframe_min_inlier_fraction = 0.6;  // ... or fewer of the selected points found a partner
  bool constant_velocity_guess = true;
  IcpOdometryConfig();
  std::string Validate() const;
};

struct IcpOdometryFrame {
  Eigen::Isometry3d T_world_cam = Eigen::Isometry3d::Identity();
  bool registered = false;  // false for the first frame and when ICP failed (pose predicted)
  bool new_keyframe = false;
  IcpResult icp;      // of this frame against its reference
  std::string error;  // why the frame could not be used (bad depth), if so
};

class IcpOdometry {
 public:
  IcpOdometry(const IcpOdometryConfig& config, const TofParameters& tof,
              const Eigen::Isometry3d& T_world_cam0 = Eigen::Isometry3d::Identity());
  IcpOdometryFrame Process(const DepthFrame& frame);
  int grid_decimation() const { return decimation_; }

 private:
  IcpOdometryConfig config_;
  TofParameters tof_;
  int decimation_ = 1;
  CameraIntrinsics grid_intrinsics_;
  IcpRegistration icp_;
  bool has_reference_ = false;
  IcpTarget reference_;  // keyframe (or previous frame) cloud, prepared
  Eigen::Isometry3d T_world_ref_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_world_last_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d velocity_ = Eigen::Isometry3d::Identity();  // T_prev_curr of the last step
  int frames_ = 0;
};

}  // namespace tofslam::frontend
