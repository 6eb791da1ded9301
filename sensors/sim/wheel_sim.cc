#include "sensors/sim/wheel_sim.h"

#include <cmath>

#include "sensors/sim/sim_random.h"

namespace tofslam::sim {

std::string WheelSimConfig::Validate() const {
  const std::string e = truth.Validate();
  if (!e.empty()) return e;
  if (!(slip_noise_m_per_sqrt_m >= 0) || !(steering_noise_rad >= 0)) {
    return "noise levels must be >= 0";
  }
  for (const SlipBurst& b : slip_bursts) {
    if (!(b.duration_s >= 0) || !(b.fraction > -1.0)) return "slip burst: bad duration/fraction";
  }
  return "";
}

std::vector<EncoderSample> SimulateEncoders(const Trajectory& trajectory,
                                            const WheelSimConfig& config, double end_s,
                                            uint64_t seed) {
  const WheelParameters& w = config.truth;
  const double half_b = 0.5 * w.track_width_m;
  Rng rng(seed, kStreamWheels, 0);
  std::vector<EncoderSample> out;
  const long n = static_cast<long>(std::floor(end_s * w.rate_hz + 1e-9));
  double angle_left = 0.0, angle_right = 0.0;  // wheel rotation, radians
  const KidnappedPath motion(trajectory, config.kidnaps);
  PathState prev = motion.At(0.0);
  for (long k = 0; k <= n; ++k) {
    const double t = static_cast<double>(k) / w.rate_hz;
    if (motion.Carried(t)) {
      prev = motion.At(motion.CarryEnd(t));  // the wheels turn again from the put-down point
      continue;
    }
    const PathState st = motion.At(t);
    if (k > 0) {
      const double ds = st.arc_length_m - prev.arc_length_m;
      const double dh = st.heading_change_rad - prev.heading_change_rad;
      double dl = ds - half_b * dh, dr = ds + half_b * dh;
      if (config.noise && config.slip_noise_m_per_sqrt_m > 0) {
        dl += rng.Gauss(config.slip_noise_m_per_sqrt_m * std::sqrt(std::abs(dl)));
        dr += rng.Gauss(config.slip_noise_m_per_sqrt_m * std::sqrt(std::abs(dr)));
      }
      for (const SlipBurst& b : config.slip_bursts) {
        if (t > b.start_s && t <= b.start_s + b.duration_s) {
          if (b.left) dl *= 1.0 + b.fraction;
          if (b.right) dr *= 1.0 + b.fraction;
        }
      }
      angle_left += dl / w.left_wheel_radius_m;
      angle_right += dr / w.right_wheel_radius_m;
    }
    prev = st;
    EncoderSample e;
    e.stamp = t;
    e.left_ticks = std::llround(angle_left / (2.0 * M_PI) * w.ticks_per_revolution);
    e.right_ticks = std::llround(angle_right / (2.0 * M_PI) * w.ticks_per_revolution);
    if (w.model == WheelModelType::kAckermann) {
      e.has_steering = true;
      e.steering_rad = std::atan(w.wheelbase_m * st.curvature_per_m) + config.steering_bias_rad;
      if (config.noise) e.steering_rad += rng.Gauss(config.steering_noise_rad);
    }
    out.push_back(e);
  }
  return out;
}

}  // namespace tofslam::sim
