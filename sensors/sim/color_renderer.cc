#include "sensors/sim/color_renderer.h"

#include <algorithm>
#include <cmath>

#include "sensors/sim/sim_random.h"
#include "sensors/sim/textures.h"

namespace tofslam::sim {

namespace {

// 4096 standard-normal samples drawn once from a fixed stream; per pixel, 12-bit indices from one
// 64-bit draw of the frame's stream pick three of them (much cheaper than Box-Muller per channel).
const std::vector<float>& GaussTable() {
  static const std::vector<float> table = [] {
    std::vector<float> t(4096);
    Rng rng(0x5EED, 0, 0);
    for (float& v : t) v = static_cast<float>(rng.Gauss());
    return t;
  }();
  return table;
}

}  // namespace

std::string ColorSimConfig::Validate() const {
  if (!(noise_sigma >= 0)) return "noise_sigma must be >= 0";
  if (!(ambient >= 0 && ambient <= 1)) return "ambient must be in [0, 1]";
  return "";
}

ColorRenderer::ColorRenderer(const CameraIntrinsics& intrinsics, const ColorSimConfig& config)
    : intrinsics_(intrinsics), config_(config), rays_(RayGrid::FromIntrinsics(intrinsics, 1)) {}

ImageRgb8 ColorRenderer::Render(const std::vector<Quad>& quads,
                                const std::vector<Material>& materials,
                                const Eigen::Isometry3d& T_world_rgb, uint64_t seed,
                                uint64_t frame_index) const {
  GBuffer gb;
  Rasterize(quads, T_world_rgb, rays_, 0.02, &gb);
  // Per-quad constants in the camera frame: unit normal and edge lengths.
  std::vector<Eigen::Vector3d> normals(quads.size());
  std::vector<double> len_u(quads.size()), len_v(quads.size());
  for (size_t i = 0; i < quads.size(); ++i) {
    normals[i] =
        (T_world_rgb.linear().transpose() * quads[i].edge_u.cross(quads[i].edge_v)).normalized();
    len_u[i] = quads[i].edge_u.norm();
    len_v[i] = quads[i].edge_v.norm();
  }
  Rng rng(seed, kStreamRgb, frame_index);
  ImageRgb8 img(gb.width, gb.height);
  const double diffuse = 1.0 - config_.ambient;
  const std::vector<float>& gauss = GaussTable();
  const float sigma = static_cast<float>(config_.noise_sigma);
  for (size_t idx = 0; idx < gb.size(); ++idx) {
    float rgb[3] = {0.08f, 0.08f, 0.09f};  // nothing hit: dark
    const int qi = gb.quad[idx];
    if (qi >= 0) {
      const Quad& q = quads[static_cast<size_t>(qi)];
      const Eigen::Vector2d& xy = rays_.xy[idx];
      const Eigen::Vector3d ray(xy.x(), xy.y(), 1.0);
      const double cos_inc = std::abs(normals[static_cast<size_t>(qi)].dot(ray)) / ray.norm();
      const double s = gb.s[idx], t = gb.t[idx];
      const Texel tex = ShadeMaterial(materials[static_cast<size_t>(q.material)],
                                      q.u_offset_m + s * len_u[static_cast<size_t>(qi)],
                                      q.v_offset_m + t * len_v[static_cast<size_t>(qi)], s, t);
      const float light = static_cast<float>(config_.ambient + diffuse * cos_inc);
      for (int c = 0; c < 3; ++c) rgb[c] = tex.rgb[c] * light;
    }
    uint8_t* px = &img.data[idx * 3];
    const uint64_t bits = config_.noise ? rng.Next() : 0;
    for (int c = 0; c < 3; ++c) {
      float value = 255.0f * rgb[c] + 0.5f;
      if (config_.noise) value += sigma * gauss[(bits >> (12 * c)) & 4095];
      px[c] = static_cast<uint8_t>(std::clamp(value, 0.0f, 255.0f));
    }
  }
  return img;
}

}  // namespace tofslam::sim
