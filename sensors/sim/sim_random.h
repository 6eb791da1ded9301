// Deterministic random numbers for the simulator. std:: distributions are implementation-defined,
// so same-seed-same-bytes needs our own: SplitMix64 for seeding, xoshiro256** for the stream,
// Box-Muller for Gaussians. Every frame gets its own stream (seed, stream tag, index), so the
// output does not depend on thread scheduling.
#pragma once

#include <cmath>
#include <cstdint>

namespace tofslam::sim {

inline uint64_t SplitMix64(uint64_t* state) {
  uint64_t z = (*state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// Hash of a few integers (texture noise, per-object layouts).
inline uint64_t HashInts(uint64_t a, uint64_t b = 0, uint64_t c = 0, uint64_t d = 0) {
  uint64_t s = a * 0x9E3779B97F4A7C15ull ^ (b + 0x632BE59BD9B4E019ull);
  uint64_t h = SplitMix64(&s);
  s ^= c * 0xD6E8FEB86659FD93ull;
  h ^= SplitMix64(&s);
  s ^= d * 0xA0761D6478BD642Full;
  h ^= SplitMix64(&s);
  return h;
}

class Rng {
 public:
  Rng(uint64_t seed, uint64_t stream = 0, uint64_t index = 0) {
    uint64_t s = HashInts(seed, stream, index);
    for (uint64_t& w : s_) w = SplitMix64(&s);
  }
  uint64_t Next() {
    const uint64_t result = Rotl(s_[1] * 5, 7) * 9;
    const uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = Rotl(s_[3], 45);
    return result;
  }
  // Uniform in [0, 1).
  double Uniform() { return static_cast<double>(Next() >> 11) * (1.0 / 9007199254740992.0); }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Standard normal (Box-Muller, both values used).
  double Gauss() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u1 = Uniform();
    while (u1 <= 1e-300) u1 = Uniform();
    const double u2 = Uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * M_PI * u2);
    has_spare_ = true;
    return r * std::cos(2.0 * M_PI * u2);
  }
  double Gauss(double sigma) { return sigma * Gauss(); }

 private:
  static uint64_t Rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  uint64_t s_[4];
  bool has_spare_ = false;
  double spare_ = 0.0;
};

// Stream tags, so that ToF noise, colour noise and wheel noise never share a stream.
enum RngStream : uint64_t { kStreamTof = 1, kStreamRgb = 2, kStreamWheels = 3, kStreamSurvey = 4 };

}  // namespace tofslam::sim
