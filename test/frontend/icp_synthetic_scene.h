// Synthetic 64x48 ToF scenes for the ICP tests and bench/icp_bench.cc: corridors made of
// axis-aligned boxes (walls, floor, cabinets, pillars, an end wall), ray-cast exactly, with
// ToF-like range noise and mixed (flying) pixels at depth edges. World: z up.
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "sensors/calibration.h"
#include "sensors/measurements.h"

namespace tofslam::testing {

struct Box {
  Eigen::Vector3d lo, hi;
};

struct SyntheticScene {
  std::vector<Box> boxes;
};

inline TofParameters SyntheticTof64x48() {
  TofParameters tof;
  tof.intrinsics.width_px = 64;
  tof.intrinsics.height_px = 48;
  tof.intrinsics.fx_px = 82.0;
  tof.intrinsics.fy_px = 82.0;
  tof.intrinsics.cx_px = 31.5;
  tof.intrinsics.cy_px = 23.5;
  tof.depth_scale_per_m = 1000.0;
  tof.min_range_m = 0.1;
  tof.max_range_m = 7.5;
  return tof;
}

// Ray / axis-aligned box: entry distance > 0, or +inf.
inline double IntersectBox(const Box& b, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-12) {
      if (o[k] < b.lo[k] || o[k] > b.hi[k]) return std::numeric_limits<double>::infinity();
      continue;
    }
    double a = (b.lo[k] - o[k]) / d[k], c = (b.hi[k] - o[k]) / d[k];
    if (a > c) std::swap(a, c);
    t0 = std::max(t0, a);
    t1 = std::min(t1, c);
    if (t0 > t1) return std::numeric_limits<double>::infinity();
  }
  return t0 > 1e-9 ? t0 : std::numeric_limits<double>::infinity();
}

// A corridor along x with walls, floor, ceiling, an end wall and a few cabinets / pillars.
inline SyntheticScene MakeCorridor(uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  SyntheticScene s;
  const double w = 1.6 + 0.8 * U(rng), h = 2.5;
  s.boxes.push_back({{-20, w / 2, -0.2}, {20, w / 2 + 0.2, h}});    // left wall
  s.boxes.push_back({{-20, -w / 2 - 0.2, -0.2}, {20, -w / 2, h}});  // right wall
  s.boxes.push_back({{-20, -w, -0.2}, {20, w, 0.0}});               // floor
  s.boxes.push_back({{-20, -w, h}, {20, w, h + 0.2}});              // ceiling
  const double end = 2.5 + 2.0 * U(rng);
  s.boxes.push_back({{end, -w, -0.2}, {end + 0.2, w, h}});  // end wall
  // Pillars / cabinets / door frames along both walls, about one per metre.
  for (double x = -0.5 + 0.5 * U(rng); x < end; x += 0.6 + 0.6 * U(rng)) {
    const double len = 0.15 + 0.5 * U(rng), depth = 0.1 + 0.3 * U(rng), height = 0.5 + 2.0 * U(rng);
    if (U(rng) < 0.6)
      s.boxes.push_back({{x, w / 2 - depth, 0.0}, {x + len, w / 2, height}});
    else
      s.boxes.push_back({{x, -w / 2, 0.0}, {x + len, -w / 2 + depth, height}});
  }
  // A few boxes standing on the floor.
  const int n = 1 + static_cast<int>(U(rng) * 3);
  for (int i = 0; i < n; ++i) {
    const double x = 0.8 + U(rng) * (end - 1.2), y = (U(rng) - 0.2) * (w / 2 - 0.3);
    const double sx = 0.2 + 0.4 * U(rng), sy = 0.2 + 0.4 * U(rng), sz = 0.2 + 0.8 * U(rng);
    s.boxes.push_back({{x, y, 0.0}, {x + sx, y + sy, sz}});
  }
  return s;
}

// Camera in the corridor, looking forward-left at the wall (as the original's side-mounted PMD).
inline Eigen::Isometry3d CorridorCameraPose(uint32_t seed) {
  std::mt19937 rng(seed * 7919u + 13u);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const double yaw = (10.0 + 30.0 * U(rng)) * M_PI / 180.0;
  const double pitch = (10.0 + 15.0 * U(rng)) * M_PI / 180.0;
  const Eigen::Vector3d f(std::cos(yaw) * std::cos(pitch), std::sin(yaw) * std::cos(pitch),
                          -std::sin(pitch));
  const Eigen::Vector3d x = f.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y = f.cross(x);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = f;
  T.translation() = Eigen::Vector3d(-0.8 + 0.6 * U(rng), -0.3 + 0.3 * U(rng), 0.6 + 0.5 * U(rng));
  return T;
}

struct ToFNoise {
  double sigma_m = 0.004;         // constant part
  double sigma_per_m2 = 0.002;    // grows with range^2 (less light returns)
  double mixed_pixel_prob = 0.5;  // at depth edges, the pixel mixes both surfaces
};

// Renders z-depth in millimetres; the PNG scale of SyntheticTof64x48().
inline DepthFrame RenderDepth(const SyntheticScene& scene, const TofParameters& tof,
                              const Eigen::Isometry3d& T_world_cam, const ToFNoise& noise,
                              uint32_t seed) {
  const CameraIntrinsics& K = tof.intrinsics;
  std::mt19937 rng(seed);
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::vector<double> z(static_cast<size_t>(K.width_px) * K.height_px, 0.0);
  for (int v = 0; v < K.height_px; ++v) {
    for (int u = 0; u < K.width_px; ++u) {
      const Eigen::Vector3d ray_c((u - K.cx_px) / K.fx_px, (v - K.cy_px) / K.fy_px, 1.0);
      const Eigen::Vector3d d = T_world_cam.linear() * ray_c;
      double t = std::numeric_limits<double>::infinity();
      for (const auto& b : scene.boxes)
        t = std::min(t, IntersectBox(b, T_world_cam.translation(), d));
      if (std::isfinite(t)) z[static_cast<size_t>(v) * K.width_px + u] = t;  // ray_c.z = 1
    }
  }
  DepthFrame f;
  f.depth = ImageU16(K.width_px, K.height_px);
  for (int v = 0; v < K.height_px; ++v) {
    for (int u = 0; u < K.width_px; ++u) {
      const size_t i = static_cast<size_t>(v) * K.width_px + u;
      double zi = z[i];
      if (!(zi > 0)) continue;
      if (u + 1 < K.width_px && z[i + 1] > 0 && std::abs(z[i + 1] - zi) > 0.2 &&
          U(rng) < noise.mixed_pixel_prob)
        zi = 0.5 * (zi + z[i + 1]);
      zi += (noise.sigma_m + noise.sigma_per_m2 * zi * zi) * N(rng);
      const double mm = zi * tof.depth_scale_per_m;
      if (mm > 0 && mm < 65535) f.depth.at(u, v) = static_cast<uint16_t>(std::lround(mm));
    }
  }
  return f;
}

// A random offset with translation norm up to max_t_m and rotation angle up to max_rot_rad.
inline Eigen::Isometry3d RandomOffset(std::mt19937& rng, double max_t_m, double max_rot_rad) {
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  Eigen::Vector3d t(N(rng), N(rng), N(rng)), a(N(rng), N(rng), N(rng));
  t = t.normalized() * max_t_m * U(rng);
  a = a.normalized() * max_rot_rad * U(rng);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(a.norm(), a.normalized()).toRotationMatrix();
  T.translation() = t;
  return T;
}

// Covariance of RandomOffset's offsets (tangent order [t, rotation vector]): a uniform direction
// and a magnitude uniform in [0, max], so each axis has variance max^2 / 9.
inline Eigen::Matrix<double, 6, 6> RandomOffsetCovariance(double max_t_m, double max_rot_rad) {
  Eigen::Matrix<double, 6, 6> c = Eigen::Matrix<double, 6, 6>::Zero();
  for (int k = 0; k < 3; ++k) {
    c(k, k) = max_t_m * max_t_m / 9.0;
    c(k + 3, k + 3) = max_rot_rad * max_rot_rad / 9.0;
  }
  return c;
}

}  // namespace tofslam::testing
