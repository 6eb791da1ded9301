// Predicted tag outlines -> one search region of the image.
#include "frontend/tag_search_region.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "frontend/apriltag_detector.h"
#include "frontend/camera_projection.h"
#include "frontend/depth_to_cloud.h"

namespace tofslam::frontend {

std::string TagSearchRegionConfig::Validate() const {
  std::ostringstream e;
  if (!(min_margin_px >= 0) || !std::isfinite(min_margin_px)) e << "min_margin_px must be >= 0; ";
  if (!(size_margin >= 0) || !std::isfinite(size_margin)) e << "size_margin must be >= 0; ";
  if (!(sigma_factor >= 0) || !std::isfinite(sigma_factor)) e << "sigma_factor must be >= 0; ";
  if (!(max_area_fraction > 0 && max_area_fraction <= 1))
    e << "max_area_fraction must be in (0, 1]; ";
  return e.str();
}

double TagPredictionAngleRad(double half_fov_rad, double sigma_xy_m, double sigma_yaw_rad,
                             double distance_m, double sigma_factor) {
  return std::min(half_fov_rad,
                  sigma_factor * (sigma_yaw_rad + sigma_xy_m / std::max(0.5, distance_m)));
}

PixelRegion TagSearchRegion(const CameraIntrinsics& k, const Eigen::Isometry3d& T_img_world,
                            const LandmarkMap& map, double max_range_m, double sigma_xy_m,
                            double sigma_yaw_rad, const TagSearchRegionConfig& config) {
  const PixelRegion whole{0, 0, k.width_px, k.height_px};
  if (!config.enabled) return whole;
  const double half_fov = std::atan(0.5 * k.width_px / k.fx_px);
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (const auto& [id, tag] : map.tags) {
    const Eigen::Vector3d centre = T_img_world * tag.T_world_tag.translation();
    if (centre.z() > max_range_m + 3 * sigma_xy_m) continue;
    int in_front = 0;
    double tx0 = 1e300, ty0 = 1e300, tx1 = -1e300, ty1 = -1e300;
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector3d p = T_img_world * (tag.T_world_tag * TagCornerInTag(i, tag.size_m));
      if (p.z() < 0.05) continue;
      ++in_front;
      const Eigen::Vector2d uv = DistortNormalized(k, p.head<2>() / p.z());
      tx0 = std::min(tx0, uv.x()), tx1 = std::max(tx1, uv.x());
      ty0 = std::min(ty0, uv.y()), ty1 = std::max(ty1, uv.y());
    }
    if (in_front == 0) continue;
    if (in_front < 4) return whole;  // straddles the image plane: no outline to trust
    // The outline moves by the pose error: heading, and position seen from the tag's distance.
    const double angle =
        TagPredictionAngleRad(half_fov, sigma_xy_m, sigma_yaw_rad, centre.z(), config.sigma_factor);
    const double m = config.min_margin_px + config.size_margin * std::max(tx1 - tx0, ty1 - ty0);
    const double mu = m + k.fx_px * std::tan(angle), mv = m + k.fy_px * std::tan(angle);
    tx0 -= mu, tx1 += mu, ty0 -= mv, ty1 += mv;
    if (tx1 < 0 || ty1 < 0 || tx0 > k.width_px || ty0 > k.height_px) continue;  // not in view
    x0 = std::min(x0, tx0), x1 = std::max(x1, tx1), y0 = std::min(y0, ty0), y1 = std::max(y1, ty1);
  }
  if (x1 < x0) return {};  // no tag predicted in this image
  PixelRegion r;
  r.x0 = static_cast<int>(std::clamp(std::floor(x0), 0.0, static_cast<double>(k.width_px)));
  r.y0 = static_cast<int>(std::clamp(std::floor(y0), 0.0, static_cast<double>(k.height_px)));
  r.x1 = static_cast<int>(std::clamp(std::ceil(x1), 0.0, static_cast<double>(k.width_px)));
  r.y1 = static_cast<int>(std::clamp(std::ceil(y1), 0.0, static_cast<double>(k.height_px)));
  const double area = static_cast<double>(r.width()) * r.height();
  if (area > config.max_area_fraction * k.width_px * k.height_px) return whole;
  return r;
}

}  // namespace tofslam::frontend
