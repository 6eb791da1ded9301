// Encoder tick counters as the boards send them -> cumulative ticks that odometry can difference.
// Counters of WheelParameters::counter_bits bits wrap around and are unwrapped here (the signed
// difference modulo 2^bits; 64-bit counters wrap too, without the int64 overflow of a plain
// subtraction). A tick jump that the wheels cannot make at max_wheel_speed_mps in the time
// between the samples is a glitch (a corrupted reading, a board reset): the sample is rejected
// and counted. When resync_after consecutive rejected samples agree with each other (plausible
// from one to the next), the counter was reset for good: the unwrapper resyncs, continuing the
// cumulative count from its last accepted value (no motion assumed across the glitch).
#pragma once

#include <cstddef>
#include <cstdint>

#include "sensors/calibration.h"
#include "sensors/measurements.h"

namespace tofslam {

struct EncoderTickStats {
  size_t accepted = 0;
  size_t wraps = 0;       // counter wrap-arounds unwrapped (either wheel)
  size_t tick_jumps = 0;  // samples rejected: faster than max_wheel_speed_mps
  size_t resyncs = 0;     // counter resets adopted
  size_t overflows = 0;   // samples rejected: the cumulative count would leave int64
};

class EncoderTickUnwrapper {
 public:
  explicit EncoderTickUnwrapper(const WheelParameters& wheels, int resync_after = 3);

  // True and *out = the sample with cumulative (unwrapped) ticks, or false when it is rejected.
  // Samples must come in increasing stamp order (the readers check that).
  bool Accept(const EncoderSample& raw, EncoderSample* out);
  const EncoderTickStats& stats() const { return stats_; }

  // Signed difference to - from of a `bits`-bit counter (the shortest way round).
  static int64_t CounterDelta(int64_t from, int64_t to, int bits);

 private:
  bool Plausible(int64_t d_left, int64_t d_right, double dt_s) const;

  WheelParameters wheels_;
  int resync_after_;
  EncoderTickStats stats_;
  bool have_last_ = false;
  EncoderSample last_raw_;        // the last accepted sample as received
  int64_t left_ = 0, right_ = 0;  // its cumulative ticks
  int candidates_ = 0;            // consecutive consistent rejected samples
  EncoderSample candidate_raw_;   // the latest of them
};

}  // namespace tofslam
