// PMD-like ToF camera model. Per pixel, supersample x supersample rays hit the scene; each return
// contributes a phasor A_i * exp(j phi_i) with phi_i = 4 pi f_mod r_i / c (inverse of eq. (1)) and
// A_i = amplitude_at_1m * nir_reflectivity * cos(incidence) / r_i^2. The pixel measures the sum:
// its amplitude is |sum| / n and its range the phase of the sum through eq. (1), wrapped to
// [0, c / (2 f_mod)). That one rule gives phase wrapping (a surface at d > 7.49 m reads
// d - 7.49 m) and flying pixels (mixed returns at depth edges land between fore- and background).
// Range noise has sigma = depth_noise_at_ref_m * (A_ref / A)^noise_exponent (millimetres close,
// centimetres far or dark); pixels with amplitude below the threshold, or nearer than
// min_range_m, read 0. The depth PNG holds optical-axis depth z (as TUM and the frontend expect),
// i.e. the measured range times z/r of the pixel-centre ray.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sensors/calibration.h"
#include "sensors/measurements.h"
#include "sensors/sim/rasterizer.h"
#include "sensors/sim/scene.h"

namespace tofslam::sim {

struct TofSimConfig {
  int supersample = 3;                  // rays per pixel edge (3: 9 rays per pixel)
  double amplitude_at_1m = 2000.0;      // amplitude of nir 1.0, head-on, at 1 m
  double depth_noise_at_ref_m = 0.003;  // range sigma at A_ref = amplitude_at_1m / 2
  double noise_exponent = 0.75;
  double max_depth_noise_m = 0.5;
  double amplitude_noise = 2.0;  // sigma, amplitude units
  bool noise = true;             // false: exact ranges and amplitudes (tests)
  std::string Validate() const;
};

class TofRenderer {
 public:
  TofRenderer(const TofParameters& tof, const TofSimConfig& config);

  // One frame seen from T_world_cam. `seed` and `frame_index` select the noise stream.
  DepthFrame Render(const std::vector<Quad>& quads_world, const std::vector<Material>& materials,
                    const Eigen::Isometry3d& T_world_cam, double stamp, uint64_t seed,
                    uint64_t frame_index) const;

  const TofParameters& tof() const { return tof_; }

 private:
  TofParameters tof_;
  TofSimConfig config_;
  RayGrid rays_;     // supersampled
  RayGrid centres_;  // one ray per pixel centre (for z / r)
};

}  // namespace tofslam::sim
