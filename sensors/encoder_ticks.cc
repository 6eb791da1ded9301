#include "sensors/encoder_ticks.h"

#include <cmath>

namespace tofslam {

EncoderTickUnwrapper::EncoderTickUnwrapper(const WheelParameters& wheels, int resync_after)
    : wheels_(wheels), resync_after_(resync_after < 1 ? 1 : resync_after) {}

int64_t EncoderTickUnwrapper::CounterDelta(int64_t from, int64_t to, int bits) {
  // Unsigned arithmetic wraps by definition; reinterpret the result as a signed difference.
  uint64_t d = static_cast<uint64_t>(to) - static_cast<uint64_t>(from);
  if (bits < 64) {
    const uint64_t range = uint64_t{1} << bits;
    d &= range - 1;
    if (d >= range / 2) return -static_cast<int64_t>(range - d);
    return static_cast<int64_t>(d);
  }
  return static_cast<int64_t>(d);
}

bool EncoderTickUnwrapper::Plausible(int64_t d_left, int64_t d_right, double dt_s) const {
  // Two ticks of slack for the quantization of both samples.
  const double dt = std::isfinite(dt_s) && dt_s > 0 ? dt_s : 0.0;
  const double max_left = wheels_.max_wheel_speed_mps * dt / wheels_.MetresPerTickLeft() + 2.0;
  const double max_right = wheels_.max_wheel_speed_mps * dt / wheels_.MetresPerTickRight() + 2.0;
  return std::abs(static_cast<double>(d_left)) <= max_left &&
         std::abs(static_cast<double>(d_right)) <= max_right;
}

bool EncoderTickUnwrapper::Accept(const EncoderSample& raw, EncoderSample* out) {
  const int bits = wheels_.counter_bits;
  if (!have_last_) {
    have_last_ = true;
    last_raw_ = raw;
    left_ = raw.left_ticks;
    right_ = raw.right_ticks;
    *out = raw;
    ++stats_.accepted;
    return true;
  }
  const int64_t dl = CounterDelta(last_raw_.left_ticks, raw.left_ticks, bits);
  const int64_t dr = CounterDelta(last_raw_.right_ticks, raw.right_ticks, bits);
  int64_t left = 0, right = 0;
  if (__builtin_add_overflow(left_, dl, &left) || __builtin_add_overflow(right_, dr, &right)) {
    ++stats_.overflows;  // a cumulative count beyond int64: no odometry can use it
    return false;
  }
  if (!Plausible(dl, dr, raw.stamp - last_raw_.stamp)) {
    const bool continues =
        candidates_ > 0 &&
        Plausible(CounterDelta(candidate_raw_.left_ticks, raw.left_ticks, bits),
                  CounterDelta(candidate_raw_.right_ticks, raw.right_ticks, bits),
                  raw.stamp - candidate_raw_.stamp);
    candidates_ = continues ? candidates_ + 1 : 1;
    candidate_raw_ = raw;
    if (candidates_ < resync_after_) {
      ++stats_.tick_jumps;
      return false;
    }
    ++stats_.resyncs;  // the counter was reset: continue from the last accepted count
    left = left_;
    right = right_;
  } else if (bits < 64 &&
             (static_cast<uint64_t>(raw.left_ticks) - static_cast<uint64_t>(last_raw_.left_ticks) !=
                  static_cast<uint64_t>(dl) ||
              static_cast<uint64_t>(raw.right_ticks) -
                      static_cast<uint64_t>(last_raw_.right_ticks) !=
                  static_cast<uint64_t>(dr))) {
    ++stats_.wraps;
  }
  candidates_ = 0;
  last_raw_ = raw;
  left_ = left;
  right_ = right;
  *out = raw;
  out->left_ticks = left;
  out->right_ticks = right;
  ++stats_.accepted;
  return true;
}

}  // namespace tofslam
