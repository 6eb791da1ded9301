// Wheel encoders of the simulated robot. The rear wheels (the encoder wheels for both models) of
// a base moving along the path travel, exactly,
//     left(s) = s - (b / 2) * dtheta(s),   right(s) = s + (b / 2) * dtheta(s)
// with b the TRUE track width and dtheta the heading change; their rotation angle is that
// distance over the TRUE wheel radius, and the cumulative tick count is that angle quantized.
// Errors a real robot has: per-sample slip noise (sigma = slip_noise_m_per_sqrt_m * sqrt(|d|),
// so its variance grows with distance), slip bursts (faults), and for Ackermann a steering
// reading = atan(wheelbase * curvature) + bias + noise. The nominal parameters in run.yaml
// differ from these true ones (truth.yaml has both).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sensors/calibration.h"
#include "sensors/measurements.h"
#include "sensors/sim/kidnap.h"
#include "sensors/sim/trajectory.h"

namespace tofslam::sim {

// During [start_s, start_s + duration_s) the chosen wheels report (1 + fraction) times their
// travelled distance (spinning on a slippery floor).
struct SlipBurst {
  double start_s = 0.0;
  double duration_s = 0.0;
  double fraction = 0.3;
  bool left = true;
  bool right = true;
};

struct WheelSimConfig {
  WheelParameters truth;  // true radii, track width, wheelbase, ticks per revolution, rate
  double slip_noise_m_per_sqrt_m = 0.001;
  double steering_bias_rad = 0.0;
  double steering_noise_rad = 0.001;
  bool noise = true;  // false: no slip noise and no steering noise (bias and bursts stay)
  std::vector<SlipBurst> slip_bursts;
  std::vector<Kidnap> kidnaps;  // no samples while carried; the ticks resume unchanged
  std::string Validate() const;
};

// Encoder samples at truth.rate_hz for stamps k / rate in [0, end_s] (none while kidnapped).
std::vector<EncoderSample> SimulateEncoders(const Trajectory& trajectory,
                                            const WheelSimConfig& config, double end_s,
                                            uint64_t seed);

}  // namespace tofslam::sim
