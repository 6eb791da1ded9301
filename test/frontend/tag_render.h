// Test helper: renders a planar scene (a wall with AprilTags from the library's own bitmaps) into
// a colour image, a ToF amplitude image and a ToF depth image, by ray casting with supersampling
// (pixel-area integration) and the camera's distortion. Used to test tag detection, pose
// estimation, depth refinement and colouring against known truth.
#pragma once

#include <apriltag/apriltag.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag36h11.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "frontend/camera_projection.h"
#include "sensors/calibration.h"
#include "sensors/image.h"

namespace tofslam::frontend::testing {

struct RenderTag {
  int id = 0;
  double size_m = 0.16;           // black-border edge
  Eigen::Isometry3d T_world_tag;  // tag frame: x right, y down, z into the tag
  std::string family = "tag36h11";
};

// A tag bitmap: total_width^2 cells, 0 black / 255 white.
struct TagBitmap {
  int total_width = 0;
  int border_width = 0;  // width_at_border
  std::vector<uint8_t> cells;
};

inline TagBitmap MakeBitmap(const std::string& family, int id) {
  apriltag_family_t* fam = family == "tag16h5" ? tag16h5_create() : tag36h11_create();
  image_u8_t* im = apriltag_to_image(fam, id);
  TagBitmap b;
  b.total_width = fam->total_width;
  b.border_width = fam->width_at_border;
  for (int y = 0; y < im->height; ++y) {
    for (int x = 0; x < im->width; ++x) b.cells.push_back(im->buf[y * im->stride + x]);
  }
  // image_u8_destroy lives in apriltag-utils; the image is two calloc blocks.
  std::free(im->buf);
  std::free(im);
  if (family == "tag16h5") {
    tag16h5_destroy(fam);
  } else {
    tag36h11_destroy(fam);
  }
  return b;
}

// The scene: an infinite wall plane (world points with n . p = d) of reflectance wall_value,
// a floor/other geometry is not needed for these tests. Tags lie on the wall.
struct Scene {
  Eigen::Vector3d wall_normal_world = Eigen::Vector3d(0, 0, 1);
  double wall_offset_m = 2.0;  // n . p = offset
  double wall_value = 200.0;   // 0..255 reflectance of the wall
  std::vector<RenderTag> tags;
  // Optional texture: a function of the wall point (world) giving RGB; empty = grey wall.
  std::vector<TagBitmap> bitmaps;  // filled by Prepare()
  void Prepare() {
    bitmaps.clear();
    for (const auto& t : tags) bitmaps.push_back(MakeBitmap(t.family, t.id));
  }
};

// Reflectance (0..255) and hit depth along a ray in the camera frame.
inline bool CastRay(const Scene& s, const Eigen::Isometry3d& T_world_cam,
                    const Eigen::Vector3d& ray_cam, double* value, Eigen::Vector3d* p_cam) {
  const Eigen::Vector3d o = T_world_cam.translation();
  const Eigen::Vector3d r = T_world_cam.linear() * ray_cam;
  const double den = s.wall_normal_world.dot(r);
  if (std::abs(den) < 1e-12) return false;
  const double lambda = (s.wall_offset_m - s.wall_normal_world.dot(o)) / den;
  if (!(lambda > 0)) return false;
  const Eigen::Vector3d p = o + lambda * r;
  *p_cam = lambda * ray_cam;
  *value = s.wall_value;
  for (size_t i = 0; i < s.tags.size(); ++i) {
    const RenderTag& t = s.tags[i];
    const TagBitmap& b = s.bitmaps[i];
    const Eigen::Vector3d q = t.T_world_tag.inverse() * p;
    const double cell = t.size_m / b.border_width;
    const double off = 0.5 * (b.total_width - b.border_width);
    const double cx = (q.x() + 0.5 * t.size_m) / cell + off;
    const double cy = (q.y() + 0.5 * t.size_m) / cell + off;
    if (cx >= 0 && cy >= 0 && cx < b.total_width && cy < b.total_width) {
      *value = b.cells[static_cast<int>(cy) * b.total_width + static_cast<int>(cx)];
    }
  }
  return true;
}

// Renders reflectance and depth with ss x ss supersampling per pixel. depth_m[i] = 0 when no hit.
inline void RenderScene(const Scene& s, const CameraIntrinsics& k,
                        const Eigen::Isometry3d& T_world_cam, int ss, std::vector<double>* value,
                        std::vector<double>* depth_m, double blur_px = 0.0) {
  value->assign(static_cast<size_t>(k.width_px) * k.height_px, 0.0);
  depth_m->assign(value->size(), 0.0);
  for (int y = 0; y < k.height_px; ++y) {
    for (int x = 0; x < k.width_px; ++x) {
      double acc = 0.0;
      int n = 0;
      for (int sy = 0; sy < ss; ++sy) {
        for (int sx = 0; sx < ss; ++sx) {
          const Eigen::Vector2d px(x - 0.5 + (sx + 0.5) / ss, y - 0.5 + (sy + 0.5) / ss);
          const Eigen::Vector2d xy = UndistortPixel(k, px);
          double v;
          Eigen::Vector3d p;
          if (CastRay(s, T_world_cam, Eigen::Vector3d(xy.x(), xy.y(), 1.0), &v, &p)) {
            acc += v;
            ++n;
          }
        }
      }
      const size_t i = static_cast<size_t>(y) * k.width_px + x;
      (*value)[i] = n ? acc / n : 0.0;
      const Eigen::Vector2d xy = UndistortPixel(k, Eigen::Vector2d(x, y));
      double v;
      Eigen::Vector3d p;
      if (CastRay(s, T_world_cam, Eigen::Vector3d(xy.x(), xy.y(), 1.0), &v, &p))
        (*depth_m)[i] = p.z();
    }
  }
  if (blur_px > 0) {
    // Separable Gaussian blur of the reflectance (a defocused or shaken camera).
    const int r = static_cast<int>(std::ceil(3 * blur_px));
    std::vector<double> w(2 * r + 1);
    double sum = 0;
    for (int i = -r; i <= r; ++i) sum += w[i + r] = std::exp(-0.5 * i * i / (blur_px * blur_px));
    for (double& v : w) v /= sum;
    std::vector<double> tmp(value->size());
    const int W = k.width_px, H = k.height_px;
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        double a = 0;
        for (int i = -r; i <= r; ++i) a += w[i + r] * (*value)[y * W + std::clamp(x + i, 0, W - 1)];
        tmp[y * W + x] = a;
      }
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        double a = 0;
        for (int i = -r; i <= r; ++i) a += w[i + r] * tmp[std::clamp(y + i, 0, H - 1) * W + x];
        (*value)[y * W + x] = a;
      }
  }
}

inline ImageRgb8 ToRgb(const CameraIntrinsics& k, const std::vector<double>& v, std::mt19937* rng,
                       double noise = 2.0) {
  ImageRgb8 im(k.width_px, k.height_px);
  std::normal_distribution<double> n(0.0, noise);
  for (size_t i = 0; i < v.size(); ++i) {
    const double g = std::clamp(v[i] + (rng ? n(*rng) : 0.0), 0.0, 255.0);
    for (int c = 0; c < 3; ++c) im.data[i * 3 + c] = static_cast<uint8_t>(std::lround(g));
  }
  return im;
}

// ToF amplitude ~ reflectance / d^2 (scaled into 16 bits) with noise, and depth in PNG units.
inline void ToTof(const TofParameters& tof, const std::vector<double>& v,
                  const std::vector<double>& d, std::mt19937* rng, double depth_noise_m,
                  ImageU16* amplitude, ImageU16* depth, double amplitude_noise = 0.02) {
  const CameraIntrinsics& k = tof.intrinsics;
  *amplitude = ImageU16(k.width_px, k.height_px);
  *depth = ImageU16(k.width_px, k.height_px);
  std::normal_distribution<double> n(0.0, 1.0);
  for (size_t i = 0; i < v.size(); ++i) {
    if (!(d[i] > 0)) continue;
    const double a =
        (v[i] + 10.0) * 40.0 / (d[i] * d[i]) * (1.0 + (rng ? amplitude_noise * n(*rng) : 0.0));
    amplitude->data[i] = static_cast<uint16_t>(std::clamp(a, 0.0, 65535.0));
    const double z = d[i] + (rng ? depth_noise_m * n(*rng) : 0.0);
    depth->data[i] = static_cast<uint16_t>(std::lround(z * tof.depth_scale_per_m));
  }
}

inline CameraIntrinsics RgbIntrinsics() {
  CameraIntrinsics k;
  k.width_px = 640;
  k.height_px = 480;
  k.fx_px = k.fy_px = 525.0;
  k.cx_px = 319.5;
  k.cy_px = 239.5;
  return k;
}

inline TofParameters TofParams() {
  TofParameters t;
  t.intrinsics.width_px = 64;
  t.intrinsics.height_px = 48;
  // ~40 x 30 degrees field of view, as the PMD S3.
  t.intrinsics.fx_px = t.intrinsics.fy_px = 88.0;
  t.intrinsics.cx_px = 31.5;
  t.intrinsics.cy_px = 23.5;
  t.depth_scale_per_m = 1000.0;
  return t;
}

// T_world_cam for a camera at `pos` looking at `target` (optical frame: z forward, y down-ish).
inline Eigen::Isometry3d LookAt(const Eigen::Vector3d& pos, const Eigen::Vector3d& target,
                                const Eigen::Vector3d& down = Eigen::Vector3d(0, 1, 0)) {
  const Eigen::Vector3d z = (target - pos).normalized();
  const Eigen::Vector3d x = down.cross(z).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = pos;
  return T;
}

}  // namespace tofslam::frontend::testing
