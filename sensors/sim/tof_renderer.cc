#include "sensors/sim/tof_renderer.h"

#include <algorithm>
#include <cmath>

#include "sensors/sim/sim_random.h"
#include "sensors/sim/textures.h"

namespace tofslam::sim {

std::string TofSimConfig::Validate() const {
  if (supersample < 1 || supersample > 8) return "supersample must be in [1, 8]";
  if (!(amplitude_at_1m > 0)) return "amplitude_at_1m must be positive";
  if (!(depth_noise_at_ref_m >= 0) || !(max_depth_noise_m >= 0)) return "noise must be >= 0";
  if (!(noise_exponent >= 0)) return "noise_exponent must be >= 0";
  if (!(amplitude_noise >= 0)) return "amplitude_noise must be >= 0";
  return "";
}

TofRenderer::TofRenderer(const TofParameters& tof, const TofSimConfig& config)
    : tof_(tof), config_(config) {
  rays_ = RayGrid::FromIntrinsics(tof.intrinsics, config.supersample);
  centres_ = RayGrid::FromIntrinsics(tof.intrinsics, 1);
}

DepthFrame TofRenderer::Render(const std::vector<Quad>& quads,
                               const std::vector<Material>& materials,
                               const Eigen::Isometry3d& T_world_cam, double stamp, uint64_t seed,
                               uint64_t frame_index) const {
  GBuffer gb;
  Rasterize(quads, T_world_cam, rays_, 0.02, &gb);
  const int W = tof_.intrinsics.width_px, H = tof_.intrinsics.height_px;
  const int S = std::max(1, config_.supersample);
  const double k_phase = 4.0 * M_PI * tof_.modulation_frequency_hz / kSpeedOfLight;
  const double unambiguous = tof_.UnambiguousRangeM();
  const double a_ref = 0.5 * config_.amplitude_at_1m;
  Rng rng(seed, kStreamTof, frame_index);
  DepthFrame frame;
  frame.stamp = stamp;
  frame.depth = ImageU16(W, H, 0);
  frame.amplitude = ImageU16(W, H, 0);
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      double re = 0.0, im = 0.0;
      for (int j = 0; j < S; ++j) {
        for (int i = 0; i < S; ++i) {
          const size_t idx = static_cast<size_t>(v * S + j) * gb.width + (u * S + i);
          const int qi = gb.quad[idx];
          if (qi < 0) continue;
          const Quad& q = quads[static_cast<size_t>(qi)];
          const Material& m = materials[static_cast<size_t>(q.material)];
          const Eigen::Vector2d& xy = rays_.xy[idx];
          const Eigen::Vector3d ray(xy.x(), xy.y(), 1.0);
          const double r = gb.z[idx] * ray.norm();
          const Eigen::Vector3d n = T_world_cam.linear().transpose() * q.edge_u.cross(q.edge_v);
          const double cos_inc = std::abs(n.dot(ray)) / (n.norm() * ray.norm());
          const double su = gb.s[idx], tv = gb.t[idx];
          const Texel tex = ShadeMaterial(m, q.u_offset_m + su * q.edge_u.norm(),
                                          q.v_offset_m + tv * q.edge_v.norm(), su, tv);
          const double a = config_.amplitude_at_1m * tex.nir * cos_inc / (r * r);
          const double phase = k_phase * r;
          re += a * std::cos(phase);
          im += a * std::sin(phase);
        }
      }
      const double n_rays = static_cast<double>(S * S);
      double amplitude = std::hypot(re, im) / n_rays;
      if (amplitude <= 0.0) continue;  // no return at all: amplitude 0, depth invalid
      double phase = std::atan2(im, re);
      if (phase < 0) phase += 2.0 * M_PI;
      double range = phase / k_phase;  // eq. (1), in [0, c / (2 f_mod))
      if (range >= unambiguous) range -= unambiguous;
      if (config_.noise) {
        const double sigma = std::min(
            config_.max_depth_noise_m,
            config_.depth_noise_at_ref_m * std::pow(a_ref / amplitude, config_.noise_exponent));
        range += rng.Gauss(sigma);
        amplitude = std::max(0.0, amplitude + rng.Gauss(config_.amplitude_noise));
      }
      const size_t pix = static_cast<size_t>(v) * W + u;
      frame.amplitude.data[pix] = static_cast<uint16_t>(std::min(65535.0, std::round(amplitude)));
      if (amplitude < tof_.amplitude_threshold || range < tof_.min_range_m ||
          range > tof_.max_range_m) {
        continue;
      }
      const Eigen::Vector2d& c = centres_.xy[pix];
      const double z = range / std::sqrt(c.x() * c.x() + c.y() * c.y() + 1.0);
      frame.depth.data[pix] =
          static_cast<uint16_t>(std::clamp(std::round(z * tof_.depth_scale_per_m), 0.0, 65535.0));
    }
  }
  return frame;
}

}  // namespace tofslam::sim
