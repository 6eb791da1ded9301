// Colour camera model: the same visibility as the ToF camera (rasterizer.h) at full resolution,
// the procedural textures, a headlight-style shading (ambient + cos(incidence)) and mild Gaussian
// pixel noise. Lens distortion is supported through the ray grid.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sensors/calibration.h"
#include "sensors/image.h"
#include "sensors/sim/rasterizer.h"
#include "sensors/sim/scene.h"

namespace tofslam::sim {

struct ColorSimConfig {
  double noise_sigma = 2.0;  // grey levels (0..255)
  double ambient = 0.55;     // share of light independent of the incidence angle
  bool noise = true;
  std::string Validate() const;
};

class ColorRenderer {
 public:
  ColorRenderer(const CameraIntrinsics& intrinsics, const ColorSimConfig& config);
  ImageRgb8 Render(const std::vector<Quad>& quads_world, const std::vector<Material>& materials,
                   const Eigen::Isometry3d& T_world_rgb, uint64_t seed, uint64_t frame_index) const;

 private:
  CameraIntrinsics intrinsics_;
  ColorSimConfig config_;
  RayGrid rays_;
};

}  // namespace tofslam::sim
