// ICP odometry: predict (constant velocity) -> register against the reference -> decide whether
// this frame becomes the new reference.
#include "frontend/icp_odometry.h"

#include <sstream>

namespace tofslam::frontend {

// Tukey: 4.1 cm ATE on the 7-Scenes frames vs 5.0 cm with Huber (bench/report).
// Measured points and least-squares normals: both DepthToCloud options assume independent range
// noise per pixel (ToF), and the 7-Scenes Kinect depth is quantized disparity, smoothed and then
// block-median decimated here, whose remaining scatter is mostly surface shape. ATE over the 700
// frames, mean of five icp_odometry settings (default, budget 1200, normal window 2, frame to
// frame, decimation 2): 4.78 cm with both off, 5.06 cm with local planes, 5.25 cm with
// line-of-sight normals, 5.12 cm with both.
IcpOdometryConfig::IcpOdometryConfig() {
  cloud.decimation = 0;
  cloud.project_to_local_plane = false;
  cloud.line_of_sight_normals = false;
  icp.kernel = RobustKernel::kTukey;
}

std::string IcpOdometryConfig::Validate() const {
  std::ostringstream e;
  DepthToCloudConfig c = cloud;
  if (c.decimation == 0) c.decimation = 1;
  e << c.Validate() << icp.Validate();
  if (max_grid_width_px < 8) e << "max_grid_width_px must be >= 8; ";
  if (!(keyframe_max_translation_m >= 0) || !(keyframe_max_rotation_rad >= 0))
    e << "keyframe thresholds must be >= 0; ";
  if (!(keyframe_min_inlier_fraction >= 0 && keyframe_min_inlier_fraction <= 1))
    e << "keyframe_min_inlier_fraction must be in [0, 1]; ";
  return e.str();
}

IcpOdometry::IcpOdometry(const IcpOdometryConfig& config, const TofParameters& tof,
                         const Eigen::Isometry3d& T_world_cam0)
    : config_(config), tof_(tof), icp_(config.icp), T_world_last_(T_world_cam0) {
  decimation_ = config.cloud.decimation;
  if (decimation_ <= 0) {
    decimation_ = 1;
    while (tof.intrinsics.width_px / decimation_ > config.max_grid_width_px) decimation_ *= 2;
  }
  config_.cloud.decimation = decimation_;
  grid_intrinsics_ = DecimatedIntrinsics(tof.intrinsics, decimation_);
}

IcpOdometryFrame IcpOdometry::Process(const DepthFrame& frame) {
  IcpOdometryFrame out;
  const Eigen::Isometry3d predicted =
      frames_ == 0 ? T_world_last_
                   : (config_.constant_velocity_guess ? T_world_last_ * velocity_ : T_world_last_);
  ++frames_;
  out.T_world_cam = predicted;
  const PointCloud cloud = DepthToCloud(frame, tof_, config_.cloud, &out.error);
  if (cloud.empty()) {
    // Nothing to register: keep the prediction, and do not trust the velocity any more.
    velocity_ = Eigen::Isometry3d::Identity();
    T_world_last_ = predicted;
    out.icp.reason = "no cloud: " + out.error;
    return out;
  }
  bool make_reference = !has_reference_;
  if (has_reference_) {
    out.icp = icp_.Align(cloud, reference_, T_world_ref_.inverse() * predicted);
    if (out.icp.converged) {
      out.registered = true;
      out.T_world_cam = T_world_ref_ * out.icp.T_target_source;
    }
    const Eigen::Isometry3d T_ref_cam = T_world_ref_.inverse() * out.T_world_cam;
    make_reference =
        config_.mode == IcpOdometryMode::kFrameToFrame || !out.registered ||
        TranslationNorm(T_ref_cam) > config_.keyframe_max_translation_m ||
        RotationAngle(T_ref_cam) > config_.keyframe_max_rotation_rad ||
        out.icp.num_inliers < config_.keyframe_min_inlier_fraction * out.icp.num_selected;
  }
  velocity_ =
      frames_ == 1 ? Eigen::Isometry3d::Identity() : T_world_last_.inverse() * out.T_world_cam;
  if (!out.registered && frames_ > 1) velocity_ = Eigen::Isometry3d::Identity();
  T_world_last_ = out.T_world_cam;
  if (make_reference) {
    reference_ = icp_.PrepareTarget(cloud, grid_intrinsics_);
    T_world_ref_ = out.T_world_cam;
    has_reference_ = true;
    out.new_keyframe = true;
  }
  return out;
}

}  // namespace tofslam::frontend
