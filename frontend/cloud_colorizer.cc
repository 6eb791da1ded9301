#include "frontend/cloud_colorizer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "frontend/camera_projection.h"

namespace tofslam::frontend {

namespace {

// Median angle between the rays of horizontally adjacent pixels of an organized cloud (radians);
// 0 when the cloud is not organized.
double MedianPixelPitchRad(const PointCloud& c) {
  if (c.pixel_index.size() != c.points.size()) return 0.0;
  std::vector<double> a;
  const size_t step = std::max<size_t>(1, c.points.size() / 500);
  for (size_t i = 0; i + 1 < c.points.size(); i += step) {
    if (c.pixel_index[i + 1] != c.pixel_index[i] + 1) continue;
    const Eigen::Vector3f u = c.points[i].normalized(), v = c.points[i + 1].normalized();
    a.push_back(std::acos(std::clamp(static_cast<double>(u.dot(v)), -1.0, 1.0)));
  }
  if (a.empty()) return 0.0;
  std::nth_element(a.begin(), a.begin() + a.size() / 2, a.end());
  return a[a.size() / 2];
}

std::array<uint8_t, 3> Bilinear(const ImageRgb8& im, double x, double y) {
  const int x0 = std::clamp(static_cast<int>(std::floor(x)), 0, im.width - 1);
  const int y0 = std::clamp(static_cast<int>(std::floor(y)), 0, im.height - 1);
  const int x1 = std::min(x0 + 1, im.width - 1), y1 = std::min(y0 + 1, im.height - 1);
  const double ax = std::clamp(x - x0, 0.0, 1.0), ay = std::clamp(y - y0, 0.0, 1.0);
  std::array<uint8_t, 3> out;
  for (int c = 0; c < 3; ++c) {
    const double v = (1 - ay) * ((1 - ax) * im.px(x0, y0)[c] + ax * im.px(x1, y0)[c]) +
                     ay * ((1 - ax) * im.px(x0, y1)[c] + ax * im.px(x1, y1)[c]);
    out[c] = static_cast<uint8_t>(std::lround(std::clamp(v, 0.0, 255.0)));
  }
  return out;
}

}  // namespace

std::string ColorizeConfig::Validate() const {
  if (zbuffer_cell_px < 0) return "zbuffer_cell_px must be >= 0";
  if (!(occlusion_margin_m >= 0) || !(occlusion_margin_per_m >= 0)) return "margins must be >= 0";
  return "";
}

ColorizeStats ColorizeCloud(const ImageRgb8& rgb, const CameraIntrinsics& k,
                            const Eigen::Isometry3d& T_cam_rgb,
                            const Eigen::Isometry3d& T_camdepth_camrgbstamp, PointCloud* cloud,
                            const ColorizeConfig& config) {
  ColorizeStats st;
  if (cloud == nullptr) return st;
  const size_t n = cloud->points.size();
  cloud->colors.assign(n, config.uncolored);
  const bool image_ok = !rgb.empty() && rgb.width > 0 && rgb.height > 0 &&
                        rgb.data.size() == static_cast<size_t>(rgb.width) * rgb.height * 3 &&
                        k.fx_px > 0 && k.fy_px > 0 && config.Validate().empty();
  if (!image_ok) {
    st.outside = n;
    return st;
  }
  // Eq. (18)/(19) with the motion between the two stamps: ToF(depth) -> ToF(rgb) -> colour.
  const Eigen::Isometry3d T_rgb_camdepth = (T_camdepth_camrgbstamp * T_cam_rgb).inverse();
  // Pixel scale between the model intrinsics and the actual image (tolerates a resized image).
  const double sx = k.width_px > 0 ? static_cast<double>(rgb.width) / k.width_px : 1.0;
  const double sy = k.height_px > 0 ? static_cast<double>(rgb.height) / k.height_px : 1.0;
  std::vector<Eigen::Vector2d> px(n);
  std::vector<double> depth(n, -1.0);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d p = T_rgb_camdepth * cloud->points[i].cast<double>();
    Eigen::Vector2d uv;
    if (!p.allFinite() || !ProjectPoint(k, p, &uv)) continue;
    uv = Eigen::Vector2d((uv.x() + 0.5) * sx - 0.5, (uv.y() + 0.5) * sy - 0.5);
    if (uv.x() < -0.5 || uv.y() < -0.5 || uv.x() > rgb.width - 0.5 || uv.y() > rgb.height - 0.5) {
      continue;
    }
    px[i] = uv;
    depth[i] = p.norm();
  }
  int cell = config.zbuffer_cell_px;
  if (cell == 0) {
    const double pitch = MedianPixelPitchRad(*cloud);
    cell = pitch > 0 ? std::max(1, static_cast<int>(std::ceil(pitch * k.fx_px * sx))) : 4;
  }
  const int gw = (rgb.width + cell - 1) / cell, gh = (rgb.height + cell - 1) / cell;
  std::vector<float> zbuf(static_cast<size_t>(gw) * gh, std::numeric_limits<float>::infinity());
  auto cell_of = [&](const Eigen::Vector2d& uv) {
    const int cx = std::clamp(static_cast<int>(std::lround(uv.x())) / cell, 0, gw - 1);
    const int cy = std::clamp(static_cast<int>(std::lround(uv.y())) / cell, 0, gh - 1);
    return static_cast<size_t>(cy) * gw + cx;
  };
  for (size_t i = 0; i < n; ++i) {
    if (depth[i] < 0) continue;
    float& z = zbuf[cell_of(px[i])];
    z = std::min(z, static_cast<float>(depth[i]));
  }
  for (size_t i = 0; i < n; ++i) {
    if (depth[i] < 0) {
      ++st.outside;
      continue;
    }
    const double nearest = zbuf[cell_of(px[i])];
    if (depth[i] > nearest + config.occlusion_margin_m + config.occlusion_margin_per_m * depth[i]) {
      ++st.occluded;
      continue;
    }
    cloud->colors[i] = Bilinear(rgb, px[i].x(), px[i].y());
    ++st.colored;
  }
  return st;
}

}  // namespace tofslam::frontend
