#include "sensors/sim/color_renderer.h"

#include <algorithm>
#include <cmath>

#include "sensors/sim/sim_random.h"
#include "sensors/sim/textures.h"

namespace tofslam::sim {

std::string ColorSimConfig::Validate() const {
  if (!(noise_sigma >= 0)) return "noise_sigma must be >= 0";
  if (!(ambient >= 0 && ambient <= 1)) return "ambient must be in [0, 1]";
  if (jpeg_quality < 1 || jpeg_quality > 100) return "jpeg_quality must be in [1, 100]";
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
    normals[i] = (T_world_rgb.linear().transpose() * quads[i].edge_u.cross(quads[i].edge_v))
                     .normalized();
    len_u[i] = quads[i].edge_u.norm();
    len_v[i] = quads[i].edge_v.norm();
  }
  Rng rng(seed, kStreamRgb, frame_index);
  ImageRgb8 img(gb.width, gb.height);
  const double diffuse = 1.0 - config_.ambient;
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
    for (int c = 0; c < 3; ++c) {
      double value = 255.0 * rgb[c];
      if (config_.noise) value += rng.Gauss(config_.noise_sigma);
      px[c] = static_cast<uint8_t>(std::clamp(std::lround(value), 0l, 255l));
    }
  }
  return img;
}

}  // namespace tofslam::sim
