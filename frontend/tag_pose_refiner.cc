#include "frontend/tag_pose_refiner.h"

#include <algorithm>
#include <cmath>

#include "frontend/camera_projection.h"

namespace tofslam::frontend {

namespace {

// Point-in-convex-quad test (corners in order, either winding).
bool InsideQuad(const std::array<Eigen::Vector2d, 4>& q, const Eigen::Vector2d& p) {
  int sign = 0;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d e = q[(i + 1) % 4] - q[i];
    const Eigen::Vector2d r = p - q[i];
    const double c = e.x() * r.y() - e.y() * r.x();
    const int s = c > 0 ? 1 : (c < 0 ? -1 : 0);
    if (s == 0) continue;
    if (sign == 0) sign = s;
    if (s != sign) return false;
  }
  return true;
}

}  // namespace

std::string TagCovarianceConfig::Validate() const {
  if (!(corner_sigma_px > 0) || !(tilt_factor > 0)) return "sigmas must be positive";
  if (!(min_cos_view > 0 && min_cos_view <= 1)) return "min_cos_view in (0, 1]";
  return "";
}

std::string TagRefineConfig::Validate() const {
  const std::string e = ransac.Validate();
  if (!e.empty()) return "ransac: " + e;
  if (!(region_scale > 0 && region_scale <= 4.0)) return "region_scale in (0, 4]";
  if (min_points < 3) return "min_points must be >= 3";
  if (!(max_innovation_chi2 > 0)) return "max_innovation_chi2 must be > 0";
  if (!(depth_sigma_m > 0) || !(offset_floor_m >= 0) || !(tilt_floor_rad >= 0)) {
    return "sigmas must be positive";
  }
  return "";
}

Matrix6d ImageTagCovariance(const Eigen::Isometry3d& T_img_tag, double tag_size_m, double focal_px,
                            const TagCovarianceConfig& c) {
  const Eigen::Vector3d t = T_img_tag.translation();
  const double d = std::max(t.norm(), 1e-3);
  const Eigen::Vector3d ray = t / d;
  const Eigen::Matrix3d R = T_img_tag.linear();
  const double cos_view = std::max(std::abs(R.col(2).dot(ray)), c.min_cos_view);
  const double unit = c.corner_sigma_px * d / (focal_px * tag_size_m);  // rad per ...
  const double s_lat = c.corner_sigma_px * d / focal_px;
  const double s_depth = unit * d / cos_view;
  const double s_roll = 2.0 * unit;
  const double s_tilt = c.tilt_factor * unit * d / tag_size_m / cos_view;
  // Translation covariance in the camera frame (ray frame), then in the tag frame.
  Eigen::Vector3d a = ray.cross(Eigen::Vector3d::UnitX());
  if (a.norm() < 1e-6) a = ray.cross(Eigen::Vector3d::UnitY());
  a.normalize();
  const Eigen::Vector3d b = ray.cross(a);
  Eigen::Matrix3d Rr;
  Rr << a, b, ray;
  const Eigen::Matrix3d C_cam =
      Rr * Eigen::Vector3d(s_lat * s_lat, s_lat * s_lat, s_depth * s_depth).asDiagonal() *
      Rr.transpose();
  Matrix6d P = Matrix6d::Zero();
  P.topLeftCorner<3, 3>() = R.transpose() * C_cam * R;
  P(3, 3) = P(4, 4) = s_tilt * s_tilt;
  P(5, 5) = s_roll * s_roll;
  return P;
}

RefinedTagPose RefineTagPoseWithDepth(const Eigen::Isometry3d& T_img_tag,
                                      const Matrix6d& image_covariance, const TagDetection& det,
                                      const CameraIntrinsics& k, const Eigen::Isometry3d& T_img_cam,
                                      const PointCloud* cloud_cam, const TagRefineConfig& config) {
  RefinedTagPose out;
  const Eigen::Isometry3d T_cam_img = T_img_cam.inverse();
  out.T_cam_tag = T_cam_img * T_img_tag;
  out.covariance = image_covariance;  // left-multiplying by a fixed T keeps the tag-frame tangent
  if (cloud_cam == nullptr || cloud_cam->empty()) {
    out.refine_reason = "no depth cloud";
    return out;
  }
  // The quad scaled about its centre (the tag, or the tag and the wall around it).
  std::array<Eigen::Vector2d, 4> quad = det.corners_px;
  for (auto& q : quad) q = det.center_px + config.region_scale * (q - det.center_px);
  std::vector<Eigen::Vector3d> pts;
  for (const auto& pf : cloud_cam->points) {
    const Eigen::Vector3d p_cam = pf.cast<double>();
    Eigen::Vector2d px;
    if (!ProjectPoint(k, T_img_cam * p_cam, &px)) continue;
    if (InsideQuad(quad, px)) pts.push_back(p_cam);
  }
  out.plane_points = static_cast<int>(pts.size());
  if (out.plane_points < config.min_points) {
    out.refine_reason = "too few depth points on the tag";
    return out;
  }
  PlaneRansacConfig rc = config.ransac;
  rc.min_inliers = std::max(rc.min_inliers, std::min(config.min_points, out.plane_points));
  const PlaneFit plane = FitPlaneRansac(pts, rc);
  if (!plane.ok) {
    out.refine_reason = "plane fit failed: " + plane.reason;
    return out;
  }
  out.plane_inliers = static_cast<int>(plane.inliers.size());
  out.plane_rms_m = plane.rms_m;
  // Orient the normal like the tag's z axis: into the tag, away from the camera.
  Eigen::Vector3d n = plane.normal;
  double offset = plane.offset_m;
  if (n.dot(plane.centroid) < 0) {
    n = -n;
    offset = -offset;
  }
  const Eigen::Matrix3d R0 = out.T_cam_tag.linear();
  const double change = std::acos(std::clamp(n.dot(R0.col(2)), -1.0, 1.0));
  if (change > config.max_normal_change_deg * M_PI / 180.0) {
    out.refine_reason = "plane normal disagrees with the image pose";
    return out;
  }
  // Plane pose: z = n, x = the image's x projected into the plane, origin where the image
  // camera's ray through the tag centre meets the plane.
  const Eigen::Vector3d z = n;
  const Eigen::Vector3d x = (R0.col(0) - R0.col(0).dot(z) * z).normalized();
  Eigen::Matrix3d Rp;
  Rp << x, z.cross(x), z;
  const Eigen::Vector3d c = T_cam_img.translation();
  const Eigen::Vector3d dir = out.T_cam_tag.translation() - c;
  const double den = n.dot(dir);
  if (std::abs(den) < 1e-9) {
    out.refine_reason = "tag plane parallel to the viewing ray";
    return out;
  }
  const double lambda = (offset - n.dot(c)) / den;
  Eigen::Isometry3d T_plane = Eigen::Isometry3d::Identity();
  T_plane.linear() = Rp;
  T_plane.translation() = c + lambda * dir;
  // Measurement of (z, tilt_x, tilt_y) in the tag tangent at the image pose.
  const Vector6d delta = LogSE3(out.T_cam_tag.inverse() * T_plane);
  const double N = static_cast<double>(plane.inliers.size());
  const double s_pt = std::max(plane.rms_m, config.depth_sigma_m);
  const double s_off = std::hypot(s_pt / std::sqrt(N), config.offset_floor_m);
  const double s_tilt =
      std::hypot(s_pt * std::sqrt(2.0) / (std::sqrt(N) * std::max(plane.spread_m, 1e-3)),
                 config.tilt_floor_rad);
  Eigen::Matrix<double, 3, 6> H = Eigen::Matrix<double, 3, 6>::Zero();
  H(0, 2) = H(1, 3) = H(2, 4) = 1.0;
  const Eigen::Vector3d zm(delta(2), delta(3), delta(4));
  const Eigen::Matrix3d Rm =
      Eigen::Vector3d(s_off * s_off, s_tilt * s_tilt, s_tilt * s_tilt).asDiagonal();
  const Matrix6d& P = image_covariance;
  const Eigen::Matrix3d S = H * P * H.transpose() + Rm;
  const double chi2 = zm.dot(S.ldlt().solve(zm));
  out.innovation_chi2 = chi2;
  if (!(chi2 <= config.max_innovation_chi2)) {
    out.refine_reason = "depth plane inconsistent with the image pose (chi2 " +
                        std::to_string(static_cast<int>(std::min(chi2, 1e9))) + ")";
    return out;
  }
  const Eigen::Matrix<double, 6, 3> K = P * H.transpose() * S.inverse();
  const Vector6d dx = K * zm;
  out.T_cam_tag = Orthonormalized(out.T_cam_tag * ExpSE3(dx));
  Matrix6d Pn = (Matrix6d::Identity() - K * H) * P;
  out.covariance = 0.5 * (Pn + Pn.transpose());
  out.depth_refined = true;
  return out;
}

}  // namespace tofslam::frontend
