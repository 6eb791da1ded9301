#include "frontend/camera_projection.h"

#include <cmath>

namespace tofslam::frontend {

Eigen::Vector2d DistortCoordinates(const std::array<double, 5>& d, const Eigen::Vector2d& xy) {
  const double x = xy.x(), y = xy.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (d[0] + r2 * (d[1] + r2 * d[4]));
  const double xd = x * radial + 2.0 * d[2] * x * y + d[3] * (r2 + 2.0 * x * x);
  const double yd = y * radial + d[2] * (r2 + 2.0 * y * y) + 2.0 * d[3] * x * y;
  return {xd, yd};
}

Eigen::Vector2d DistortNormalized(const CameraIntrinsics& k, const Eigen::Vector2d& xy) {
  const Eigen::Vector2d d = k.HasDistortion() ? DistortCoordinates(k.distortion, xy) : xy;
  return {k.fx_px * d.x() + k.cx_px, k.fy_px * d.y() + k.cy_px};
}

bool ProjectPoint(const CameraIntrinsics& k, const Eigen::Vector3d& p_cam, Eigen::Vector2d* px) {
  if (!(p_cam.z() > 1e-9)) return false;
  *px = DistortNormalized(k, p_cam.head<2>() / p_cam.z());
  return true;
}

bool UndistortCoordinates(const std::array<double, 5>& d, const Eigen::Vector2d& distorted,
                          Eigen::Vector2d* undistorted) {
  constexpr int kMaxIterations = 50;
  constexpr double kStepSquared = 1e-24, kMaxResidual = 1e-6;
  Eigen::Vector2d xy = distorted;
  for (int it = 0; it < kMaxIterations; ++it) {
    const double x = xy.x(), y = xy.y();
    const double r2 = x * x + y * y;
    const double radial = 1.0 + r2 * (d[0] + r2 * (d[1] + r2 * d[4]));
    if (!(std::abs(radial) > 1e-6)) break;
    const double dx = 2.0 * d[2] * x * y + d[3] * (r2 + 2.0 * x * x);
    const double dy = d[2] * (r2 + 2.0 * y * y) + 2.0 * d[3] * x * y;
    const Eigen::Vector2d next((distorted.x() - dx) / radial, (distorted.y() - dy) / radial);
    const bool converged = (next - xy).squaredNorm() < kStepSquared;
    xy = next;
    if (converged) break;
  }
  *undistorted = xy;
  return xy.allFinite() && (DistortCoordinates(d, xy) - distorted).norm() <= kMaxResidual;
}

Eigen::Vector2d UndistortPixel(const CameraIntrinsics& k, const Eigen::Vector2d& px) {
  const Eigen::Vector2d xd((px.x() - k.cx_px) / k.fx_px, (px.y() - k.cy_px) / k.fy_px);
  if (!k.HasDistortion()) return xd;
  Eigen::Vector2d xy;
  UndistortCoordinates(k.distortion, xd, &xy);
  return xy;
}

// Each image edge is a plane through the camera centre, u = -0.5: fx x + (cx + 0.5) z = 0, and
// u = width - 0.5; 1 mm of margin for the caller's float arithmetic.
bool BallMayProjectInto(const CameraIntrinsics& k, double min_z, double max_z,
                        const Eigen::Vector3d& centre, double radius) {
  const double reach = radius + 1e-3;
  if (centre.z() + reach <= min_z || centre.z() - reach >= max_z) return false;
  const auto inside = [&](double f, double a, double x) {  // half-space f x + a z >= 0
    return (f * x + a * centre.z()) / std::hypot(f, a) >= -reach;
  };
  return inside(k.fx_px, k.cx_px + 0.5, centre.x()) &&
         inside(-k.fx_px, k.width_px - 0.5 - k.cx_px, centre.x()) &&
         inside(k.fy_px, k.cy_px + 0.5, centre.y()) &&
         inside(-k.fy_px, k.height_px - 0.5 - k.cy_px, centre.y());
}

}  // namespace tofslam::frontend
