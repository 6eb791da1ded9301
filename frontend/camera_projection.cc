#include "frontend/camera_projection.h"

namespace tofslam::frontend {

Eigen::Vector2d DistortNormalized(const CameraIntrinsics& k, const Eigen::Vector2d& xy) {
  const auto& d = k.distortion;
  const double x = xy.x(), y = xy.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (d[0] + r2 * (d[1] + r2 * d[4]));
  const double xd = x * radial + 2.0 * d[2] * x * y + d[3] * (r2 + 2.0 * x * x);
  const double yd = y * radial + d[2] * (r2 + 2.0 * y * y) + 2.0 * d[3] * x * y;
  return {k.fx_px * xd + k.cx_px, k.fy_px * yd + k.cy_px};
}

bool ProjectPoint(const CameraIntrinsics& k, const Eigen::Vector3d& p_cam, Eigen::Vector2d* px) {
  if (!(p_cam.z() > 1e-9)) return false;
  *px = DistortNormalized(k, p_cam.head<2>() / p_cam.z());
  return true;
}

Eigen::Vector2d UndistortPixel(const CameraIntrinsics& k, const Eigen::Vector2d& px) {
  const Eigen::Vector2d xd((px.x() - k.cx_px) / k.fx_px, (px.y() - k.cy_px) / k.fy_px);
  if (!k.HasDistortion()) return xd;
  const auto& d = k.distortion;
  Eigen::Vector2d xy = xd;
  // The same fixed-point scheme as cv::undistortPoints, with more iterations.
  for (int it = 0; it < 30; ++it) {
    const double x = xy.x(), y = xy.y();
    const double r2 = x * x + y * y;
    const double radial = 1.0 + r2 * (d[0] + r2 * (d[1] + r2 * d[4]));
    const double dx = 2.0 * d[2] * x * y + d[3] * (r2 + 2.0 * x * x);
    const double dy = d[2] * (r2 + 2.0 * y * y) + 2.0 * d[3] * x * y;
    const Eigen::Vector2d next((xd.x() - dx) / radial, (xd.y() - dy) / radial);
    if ((next - xy).squaredNorm() < 1e-24) {
      xy = next;
      break;
    }
    xy = next;
  }
  return xy;
}

}  // namespace tofslam::frontend
