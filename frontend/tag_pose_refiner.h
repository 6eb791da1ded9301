// Tag pose covariance from the image, and its refinement with the ToF depth points on the tag
// (the paper's section 3.1 uses "the 3D values of the marked pixels ... with RANSAC"): a RANSAC
// plane through the cloud points that project inside the tag quad gives the tag's depth and tilt,
// which a 64x48 image alone measures poorly; it is fused with the image pose as a linear-Gaussian
// update in the tag frame's tangent space (right perturbation, [dp, dtheta], sensors/geometry.h).
//
// Image covariance model (heuristic, documented): with corner noise sigma_px, focal f, tag size s,
// distance d and viewing angle a (between the ray to the tag and the tag normal):
//   lateral  sigma = sigma_px d / f                   (perpendicular to the ray, both axes)
//   depth    sigma = sigma_px d^2 / (f s) / cos a     (along the ray)
//   in-plane rotation  sigma = 2 sigma_px d / (f s)
//   tilt (about tag x, y)  sigma = tilt_factor sigma_px d^2 / (f s^2) / cos a
// (tilt is seen only through the foreshortening of the tag: second order, so d^2 / s^2).
// so the information falls with distance and with the viewing angle.
// Plane model: offset sigma = max(rms, depth_sigma) / sqrt(N), tilt sigma = offset sigma * sqrt(2)
// / spread, each with a floor for the ToF's systematic errors.
#pragma once

#include <Eigen/Geometry>
#include <string>

#include "frontend/apriltag_detector.h"
#include "frontend/plane_ransac.h"
#include "sensors/calibration.h"
#include "sensors/geometry.h"
#include "sensors/point_cloud.h"

namespace tofslam::frontend {

struct TagCovarianceConfig {
  double corner_sigma_px = 0.5;
  double tilt_factor = 0.25;
  double min_cos_view = 0.25;  // viewing angles beyond ~75 deg are treated as 75 deg
  std::string Validate() const;
};

struct TagRefineConfig {
  PlaneRansacConfig ransac;  // inlier threshold 2 cm by default
  // Points inside the tag quad scaled about its centre: > 1 also uses the wall around the tag (a
  // tag on a wall is coplanar with it; RANSAC drops what is not on the plane).
  double region_scale = 2.0;
  int min_points = 8;                   // fewer points on the tag: image pose only
  double depth_sigma_m = 0.01;          // ToF depth noise floor per point
  double offset_floor_m = 0.003;        // systematic floor of the plane offset
  double tilt_floor_rad = 0.005;        // systematic floor of the plane tilt
  double max_normal_change_deg = 30.0;  // plane disagreeing more with the image: not used
  // Consistency of the plane with the image pose: the innovation (offset and two tilts) against
  // its covariance (image + plane) must pass this chi2 (3 dof, 99.9 %); otherwise the plane is a
  // different surface (the wall behind a small tag, a person in front) and is not used.
  double max_innovation_chi2 = 16.27;
  std::string Validate() const;
};

// Covariance of T_cam_tag (tag-frame tangent) from the image alone.
Matrix6d ImageTagCovariance(const Eigen::Isometry3d& T_img_tag, double tag_size_m, double focal_px,
                            const TagCovarianceConfig& config);

struct RefinedTagPose {
  Eigen::Isometry3d T_cam_tag = Eigen::Isometry3d::Identity();  // ToF camera frame
  Matrix6d covariance = Matrix6d::Identity();                   // tag-frame tangent
  bool depth_refined = false;
  std::string refine_reason;  // why the depth was not used, when it was not
  int plane_points = 0;       // points inside the tag region
  int plane_inliers = 0;
  double plane_rms_m = 0.0;
  double innovation_chi2 = 0.0;  // of the plane against the image pose (when a plane was fitted)
};

// Refines the image pose T_img_tag (camera `img`: the colour camera or the ToF camera itself)
// with the points of cloud_cam (ToF frame) that project inside the detection's quad in the image.
// T_img_cam maps ToF-frame points into the image camera's frame at the image's stamp (for the
// amplitude image: identity). Never throws; returns the image pose when the depth cannot help.
RefinedTagPose RefineTagPoseWithDepth(const Eigen::Isometry3d& T_img_tag,
                                      const Matrix6d& image_covariance,
                                      const TagDetection& detection,
                                      const CameraIntrinsics& image_intrinsics,
                                      const Eigen::Isometry3d& T_img_cam,
                                      const PointCloud* cloud_cam, const TagRefineConfig& config);

}  // namespace tofslam::frontend
