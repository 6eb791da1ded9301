// Encoder tick unwrapping (issue 18 item 7): narrow counters that wrap are unwrapped exactly,
// impossible jumps are rejected and counted, a counter reset resyncs, and 64-bit extremes never
// overflow (WheelOdometry's tick difference: test/frontend/wheel_odometry_test.cc).
#include "sensors/encoder_ticks.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <vector>

namespace tofslam {
namespace {

WheelParameters Wheels(int bits) {
  WheelParameters w;
  w.counter_bits = bits;
  w.ticks_per_revolution = 1024;
  w.left_wheel_radius_m = w.right_wheel_radius_m = 0.1;  // 0.61 mm per tick
  w.max_wheel_speed_mps = 5.0;
  return w;
}

EncoderSample Sample(double t, int64_t l, int64_t r) {
  EncoderSample s;
  s.stamp = t;
  s.left_ticks = l;
  s.right_ticks = r;
  return s;
}

TEST(EncoderTicks, CounterDeltaTakesTheShortWayRound) {
  EXPECT_EQ(EncoderTickUnwrapper::CounterDelta(65530, 4, 16), 10);
  EXPECT_EQ(EncoderTickUnwrapper::CounterDelta(4, 65530, 16), -10);
  EXPECT_EQ(EncoderTickUnwrapper::CounterDelta(100, 90, 16), -10);
  const int64_t max = std::numeric_limits<int64_t>::max(),
                min = std::numeric_limits<int64_t>::min();
  EXPECT_EQ(EncoderTickUnwrapper::CounterDelta(max, min, 64), 1);
  EXPECT_EQ(EncoderTickUnwrapper::CounterDelta(min, max, 64), -1);
  EXPECT_EQ(EncoderTickUnwrapper::CounterDelta(-5, 5, 64), 10);
}

// A 16-bit counter driven forward at 1 m/s for 100 s wraps twice; unwrapping restores the
// true counts exactly, so odometry equals that of an unwrapped counter.
TEST(EncoderTicks, SixteenBitWrapIsUnwrappedExactly) {
  EncoderTickUnwrapper u(Wheels(16));
  std::vector<EncoderSample> truth;
  for (int i = 0; i <= 10000; ++i) {
    const int64_t l = 60000 + i * 16, r = 60000 + i * 15;  // ~1 m/s at 100 Hz
    truth.push_back(Sample(0.01 * i, l, r));
    EncoderSample out;
    ASSERT_TRUE(u.Accept(Sample(0.01 * i, l % 65536, r % 65536), &out)) << i;
    EXPECT_EQ(out.left_ticks, l);
    EXPECT_EQ(out.right_ticks, r);
  }
  EXPECT_GE(u.stats().wraps, 2u);
  EXPECT_EQ(u.stats().tick_jumps, 0u);
}

// A glitch of 30000 ticks in 10 ms (18 m/s) is rejected; the stream goes on unchanged.
TEST(EncoderTicks, ImpossibleJumpIsRejectedAndCounted) {
  EncoderTickUnwrapper u(Wheels(32));
  EncoderSample out;
  ASSERT_TRUE(u.Accept(Sample(0.00, 1000, 1000), &out));
  ASSERT_TRUE(u.Accept(Sample(0.01, 1010, 1010), &out));
  EXPECT_FALSE(u.Accept(Sample(0.02, 31010, 1020), &out));
  ASSERT_TRUE(u.Accept(Sample(0.03, 1030, 1030), &out));
  EXPECT_EQ(out.left_ticks, 1030);
  EXPECT_EQ(u.stats().tick_jumps, 1u);
  EXPECT_EQ(u.stats().resyncs, 0u);
}

// A board reset (counts restart at 0): after three consistent samples the unwrapper resyncs and
// the cumulative count continues from where it was.
TEST(EncoderTicks, CounterResetResyncs) {
  EncoderTickUnwrapper u(Wheels(32));
  EncoderSample out;
  ASSERT_TRUE(u.Accept(Sample(0.00, 500000, 500000), &out));
  EXPECT_FALSE(u.Accept(Sample(0.01, 0, 0), &out));
  EXPECT_FALSE(u.Accept(Sample(0.02, 10, 10), &out));
  ASSERT_TRUE(u.Accept(Sample(0.03, 20, 20), &out));
  EXPECT_EQ(out.left_ticks, 500000);
  ASSERT_TRUE(u.Accept(Sample(0.04, 30, 30), &out));
  EXPECT_EQ(out.left_ticks, 500010);
  EXPECT_EQ(u.stats().tick_jumps, 2u);
  EXPECT_EQ(u.stats().resyncs, 1u);
}

// int64 extremes: no signed overflow anywhere (UBSan would flag it), odometry stays finite.
TEST(EncoderTicks, Int64ExtremesDoNotOverflow) {
  const int64_t max = std::numeric_limits<int64_t>::max(),
                min = std::numeric_limits<int64_t>::min();
  EncoderTickUnwrapper u(Wheels(64));
  EncoderSample out;
  ASSERT_TRUE(u.Accept(Sample(0.0, max - 2, max - 2), &out));
  EXPECT_FALSE(u.Accept(Sample(0.01, min + 3, min + 3), &out));  // would leave int64
  EXPECT_EQ(u.stats().overflows, 1u);
}

}  // namespace
}  // namespace tofslam
