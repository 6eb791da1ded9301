#include "sensors/sim/rasterizer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>

namespace tofslam::sim {

RayGrid RayGrid::FromIntrinsics(const CameraIntrinsics& k, int supersample) {
  const int S = std::max(1, supersample);
  RayGrid g;
  g.width = k.width_px * S;
  g.height = k.height_px * S;
  // Sub-ray U sits at pixel coordinate (U + 0.5) / S - 0.5, i.e. an S-times finer pinhole grid.
  g.fx = k.fx_px * S;
  g.fy = k.fy_px * S;
  g.cx = (k.cx_px + 0.5) * S - 0.5;
  g.cy = (k.cy_px + 0.5) * S - 0.5;
  g.xy.resize(static_cast<size_t>(g.width) * g.height);
  if (!k.HasDistortion()) {
    g.regular = true;
    for (int v = 0; v < g.height; ++v) {
      for (int u = 0; u < g.width; ++u) {
        g.xy[static_cast<size_t>(v) * g.width + u] = {(u - g.cx) / g.fx, (v - g.cy) / g.fy};
      }
    }
    return g;
  }
  std::vector<cv::Point2d> pixels;
  pixels.reserve(g.xy.size());
  for (int v = 0; v < g.height; ++v) {
    for (int u = 0; u < g.width; ++u) {
      pixels.emplace_back((u + 0.5) / S - 0.5, (v + 0.5) / S - 0.5);
    }
  }
  const cv::Matx33d K(k.fx_px, 0, k.cx_px, 0, k.fy_px, k.cy_px, 0, 0, 1);
  std::vector<double> dist(k.distortion.begin(), k.distortion.end());
  std::vector<cv::Point2d> normalized;
  cv::undistortPoints(pixels, normalized, K, dist, cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-12));
  for (size_t i = 0; i < normalized.size(); ++i) g.xy[i] = {normalized[i].x, normalized[i].y};
  return g;
}

void GBuffer::Reset(int w, int h) {
  width = w;
  height = h;
  const size_t n = static_cast<size_t>(w) * h;
  z.assign(n, std::numeric_limits<double>::infinity());
  quad.assign(n, -1);
  s.assign(n, 0.f);
  t.assign(n, 0.f);
}

namespace {

struct CamQuad {
  Eigen::Vector3d p0, eu, ev, n;
  double np0;
  Eigen::Vector3d eu_scaled, ev_scaled;  // edge / |edge|^2, so s = (P - p0) . eu_scaled
};

// Normalized-coordinate bounding box of the quad's part in front of z = near (Sutherland-Hodgman
// against one plane). False when nothing is in front.
bool ProjectedBox(const Eigen::Vector3d c[4], double near_m, double* xmin, double* xmax,
                  double* ymin, double* ymax) {
  *xmin = *ymin = std::numeric_limits<double>::infinity();
  *xmax = *ymax = -std::numeric_limits<double>::infinity();
  bool any = false;
  auto add = [&](const Eigen::Vector3d& p) {
    const double x = p.x() / p.z(), y = p.y() / p.z();
    *xmin = std::min(*xmin, x);
    *xmax = std::max(*xmax, x);
    *ymin = std::min(*ymin, y);
    *ymax = std::max(*ymax, y);
    any = true;
  };
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d& a = c[i];
    const Eigen::Vector3d& b = c[(i + 1) % 4];
    const bool ina = a.z() >= near_m, inb = b.z() >= near_m;
    if (ina) add(a);
    if (ina != inb) add(a + (b - a) * ((near_m - a.z()) / (b.z() - a.z())));
  }
  return any;
}

}  // namespace

void Rasterize(const std::vector<Quad>& quads_world, const Eigen::Isometry3d& T_world_cam,
               const RayGrid& grid, double near_m, GBuffer* gb) {
  gb->Reset(grid.width, grid.height);
  const Eigen::Isometry3d T_cam_world = T_world_cam.inverse();
  const double gxmin = grid.regular ? (-0.5 - grid.cx) / grid.fx : -1e9;
  const double gxmax = grid.regular ? (grid.width - 0.5 - grid.cx) / grid.fx : 1e9;
  const double gymin = grid.regular ? (-0.5 - grid.cy) / grid.fy : -1e9;
  const double gymax = grid.regular ? (grid.height - 0.5 - grid.cy) / grid.fy : 1e9;
  for (size_t qi = 0; qi < quads_world.size(); ++qi) {
    const Quad& qw = quads_world[qi];
    CamQuad q;
    q.p0 = T_cam_world * qw.origin;
    q.eu = T_cam_world.linear() * qw.edge_u;
    q.ev = T_cam_world.linear() * qw.edge_v;
    const Eigen::Vector3d corners[4] = {q.p0, q.p0 + q.eu, q.p0 + q.eu + q.ev, q.p0 + q.ev};
    double xmin, xmax, ymin, ymax;
    if (!ProjectedBox(corners, near_m, &xmin, &xmax, &ymin, &ymax)) continue;
    if (xmax < gxmin || xmin > gxmax || ymax < gymin || ymin > gymax) continue;
    q.n = q.eu.cross(q.ev);
    q.np0 = q.n.dot(q.p0);
    if (std::abs(q.np0) < 1e-12 * q.n.norm()) continue;  // plane through the camera: edge-on
    q.eu_scaled = q.eu / q.eu.squaredNorm();
    q.ev_scaled = q.ev / q.ev.squaredNorm();
    const int id = static_cast<int>(qi);
    auto test = [&](size_t idx, double x, double y) {
      const double denom = q.n.x() * x + q.n.y() * y + q.n.z();
      if (denom == 0.0) return;
      const double z = q.np0 / denom;
      if (!(z > near_m) || z >= gb->z[idx]) return;
      const Eigen::Vector3d d(z * x - q.p0.x(), z * y - q.p0.y(), z - q.p0.z());
      const double s = d.dot(q.eu_scaled);
      if (s < 0.0 || s > 1.0) return;
      const double t = d.dot(q.ev_scaled);
      if (t < 0.0 || t > 1.0) return;
      gb->z[idx] = z;
      gb->quad[idx] = id;
      gb->s[idx] = static_cast<float>(s);
      gb->t[idx] = static_cast<float>(t);
    };
    if (grid.regular) {
      const int u0 = std::max(0, static_cast<int>(std::floor(xmin * grid.fx + grid.cx)));
      const int u1 =
          std::min(grid.width - 1, static_cast<int>(std::ceil(xmax * grid.fx + grid.cx)));
      const int v0 = std::max(0, static_cast<int>(std::floor(ymin * grid.fy + grid.cy)));
      const int v1 =
          std::min(grid.height - 1, static_cast<int>(std::ceil(ymax * grid.fy + grid.cy)));
      for (int v = v0; v <= v1; ++v) {
        const double y = (v - grid.cy) / grid.fy;
        for (int u = u0; u <= u1; ++u) {
          test(static_cast<size_t>(v) * grid.width + u, (u - grid.cx) / grid.fx, y);
        }
      }
    } else {
      for (size_t i = 0; i < grid.xy.size(); ++i) {
        const Eigen::Vector2d& p = grid.xy[i];
        if (p.x() < xmin || p.x() > xmax || p.y() < ymin || p.y() > ymax) continue;
        test(i, p.x(), p.y());
      }
    }
  }
}

}  // namespace tofslam::sim
