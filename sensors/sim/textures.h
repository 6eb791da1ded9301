// Procedural textures: colour (linear RGB in [0, 1]) and near-infrared reflectivity (what the
// ToF camera's amplitude sees) of a material at a point of a quad. Deterministic per world: the
// layout depends on the material's layout_seed (from the scenario's world_seed), never on --seed.
#pragma once

#include <Eigen/Core>

#include "sensors/sim/scene.h"

namespace tofslam::sim {

struct Texel {
  Eigen::Vector3f rgb;
  float nir = 0.5f;
};

// u_m, v_m: metres along the quad's edges; s, t: the same normalized to [0, 1].
Texel ShadeMaterial(const Material& m, double u_m, double v_m, double s, double t);

// Smooth value noise in [0, 1] (for tests and textures).
float ValueNoise(double x, double y, uint64_t seed);

}  // namespace tofslam::sim
