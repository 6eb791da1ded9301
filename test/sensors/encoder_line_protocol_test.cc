// The encoder line protocol: every field error is named, comments and CRLF are tolerated, time
// offsets apply, and a stream rejects (and counts) stamps that do not increase.
#include "sensors/live/encoder_line_protocol.h"

#include <gtest/gtest.h>

#include <random>

namespace tofslam {
namespace {

TEST(EncoderLineProtocol, ParsesThreeAndFourColumnLines) {
  EncoderLineResult r = ParseEncoderLine("12.5 100 -200", {});
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_DOUBLE_EQ(r.sample.stamp, 12.5);
  EXPECT_EQ(r.sample.left_ticks, 100);
  EXPECT_EQ(r.sample.right_ticks, -200);
  EXPECT_FALSE(r.sample.has_steering);

  r = ParseEncoderLine("\t13.25\t9000000000  7 -0.125\r\n", {});
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_DOUBLE_EQ(r.sample.stamp, 13.25);
  EXPECT_EQ(r.sample.left_ticks, 9000000000LL);  // beyond 32 bits
  EXPECT_EQ(r.sample.right_ticks, 7);
  EXPECT_TRUE(r.sample.has_steering);
  EXPECT_DOUBLE_EQ(r.sample.steering_rad, -0.125);
}

TEST(EncoderLineProtocol, CommentsAndBlankLinesAreEmpty) {
  for (const char* line : {"", "   ", "\r\n", "# stamp left right", "  # indented comment"}) {
    const EncoderLineResult r = ParseEncoderLine(line, {});
    EXPECT_EQ(r.status, EncoderLineStatus::kEmpty) << "'" << line << "'";
  }
  const EncoderLineResult r = ParseEncoderLine("1.0 2 3 # trailing note", {});
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.sample.right_ticks, 3);
}

TEST(EncoderLineProtocol, ErrorsNameTheField) {
  struct Case {
    const char* line;
    const char* error;
  };
  const Case cases[] = {
      {"1.0 2 x", "field right_ticks: 'x' is not an integer"},
      {"1.0 2.5 3", "field left_ticks: '2.5' is not an integer"},
      {"abc 2 3", "field stamp: 'abc' is not a number"},
      {"nan 2 3", "field stamp: 'nan' is not finite"},
      {"1.0 2 3 left", "field steering_rad: 'left' is not a number"},
      {"1.0 2 3 inf", "field steering_rad: 'inf' is not finite"},
      {"1.0 2 99999999999999999999", "field right_ticks: '99999999999999999999' is not an integer"},
      {"1.0 2", "expected 'stamp left_ticks right_ticks [steering_rad]' but found 2 fields"},
      {"1 2 3 4 5", "expected 'stamp left_ticks right_ticks [steering_rad]' but found 5 fields"},
  };
  for (const Case& c : cases) {
    const EncoderLineResult r = ParseEncoderLine(c.line, {});
    EXPECT_EQ(r.status, EncoderLineStatus::kError) << c.line;
    EXPECT_EQ(r.error, c.error) << c.line;
  }
}

TEST(EncoderLineProtocol, OffsetAndArrivalTime) {
  EncoderProtocolOptions o;
  o.time_offset_s = 100.25;
  EncoderLineResult r = ParseEncoderLine("2.5 1 1", o, 7000.0);
  ASSERT_TRUE(r.ok());
  EXPECT_DOUBLE_EQ(r.sample.stamp, 102.75);
  o.use_arrival_time = true;
  r = ParseEncoderLine("2.5 1 1", o, 7000.0);
  ASSERT_TRUE(r.ok());
  EXPECT_DOUBLE_EQ(r.sample.stamp, 7100.25);
}

TEST(EncoderLineProtocol, ValidateRejectsContradictions) {
  EncoderProtocolOptions o;
  EXPECT_EQ(o.Validate(), "");
  o.use_arrival_time = true;
  o.align_to_arrival = true;
  EXPECT_NE(o.Validate(), "");
  o = {};
  o.time_offset_s = std::numeric_limits<double>::infinity();
  EXPECT_NE(o.Validate(), "");
}

TEST(EncoderStreamDecoder, RejectsAndCountsNonMonotonicStamps) {
  EncoderStreamDecoder d;
  std::vector<EncoderSample> out;
  d.Feed("1.0 10 10\n2.0 20 20\n2.0 21 21\n1.5 22 22\n3.0 30 30\nbad line\n", 0.0, &out);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_DOUBLE_EQ(out[0].stamp, 1.0);
  EXPECT_DOUBLE_EQ(out[1].stamp, 2.0);
  EXPECT_DOUBLE_EQ(out[2].stamp, 3.0);
  EXPECT_EQ(d.stats().lines, 6u);
  EXPECT_EQ(d.stats().samples, 3u);
  EXPECT_EQ(d.stats().non_monotonic, 2u);
  EXPECT_EQ(d.stats().parse_errors, 1u);
  EXPECT_EQ(d.stats().last_error,
            "expected 'stamp left_ticks right_ticks [steering_rad]' but "
            "found 2 fields");
  const EncoderLineResult r = d.Accept("2.5 1 1", 0.0);
  EXPECT_EQ(r.error, "stamp 2.500000 does not increase (previous 3.000000)");
}

// A stream split at every possible byte boundary decodes to the same readings.
TEST(EncoderStreamDecoder, LinesSplitAcrossReads) {
  const std::string text = "# header\r\n0.01 1 2\r\n0.02 3 4 0.1\n\n0.03 5 6\r0.04 7 8\n";
  std::mt19937 rng(42);
  for (int trial = 0; trial < 50; ++trial) {
    EncoderStreamDecoder d;
    std::vector<EncoderSample> out;
    size_t pos = 0;
    while (pos < text.size()) {
      const size_t n = std::min<size_t>(1 + rng() % 7, text.size() - pos);
      d.Feed(std::string_view(text).substr(pos, n), 0.0, &out);
      pos += n;
    }
    ASSERT_EQ(out.size(), 4u) << "trial " << trial;
    for (int i = 0; i < 4; ++i) {
      EXPECT_DOUBLE_EQ(out[i].stamp, 0.01 * (i + 1));
      EXPECT_EQ(out[i].left_ticks, 2 * i + 1);
      EXPECT_EQ(out[i].right_ticks, 2 * i + 2);
    }
    EXPECT_TRUE(out[1].has_steering);
    EXPECT_EQ(d.stats().parse_errors, 0u);
  }
}

TEST(EncoderStreamDecoder, EndMessageTerminatesTheLastLine) {
  EncoderStreamDecoder d;
  std::vector<EncoderSample> out;
  d.Feed("1.0 1 1\n2.0 2 2", 0.0, &out);
  EXPECT_EQ(out.size(), 1u);
  d.EndMessage(0.0, &out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[1].left_ticks, 2);
}

TEST(EncoderStreamDecoder, OverlongLinesAreDroppedWithBoundedMemory) {
  EncoderProtocolOptions o;
  o.max_line_bytes = 32;
  EncoderStreamDecoder d(o);
  std::vector<EncoderSample> out;
  d.Feed(std::string(1000, '7'), 0.0, &out);
  d.Feed(std::string(1000, '7') + "\n1.0 1 1\n", 0.0, &out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_DOUBLE_EQ(out[0].stamp, 1.0);
  EXPECT_EQ(d.stats().parse_errors, 1u);
  EXPECT_NE(d.stats().last_error.find("longer than 32 bytes"), std::string::npos);
}

TEST(EncoderStreamDecoder, AlignToArrivalUsesTheFirstReading) {
  EncoderProtocolOptions o;
  o.align_to_arrival = true;
  o.time_offset_s = -0.002;  // e.g. a known 2 ms transport delay
  EncoderStreamDecoder d(o);
  std::vector<EncoderSample> out;
  d.Feed("5.0 1 1\n", 1000.0, &out);
  d.Feed("5.1 2 2\n", 1000.5, &out);  // arrival jitter must not move the stamps
  ASSERT_EQ(out.size(), 2u);
  EXPECT_NEAR(out[0].stamp, 999.998, 1e-9);
  EXPECT_NEAR(out[1].stamp, 1000.098, 1e-9);
}

TEST(EncoderStreamDecoder, ArrivalTimeKeepsReadingsOfOneReadDistinct) {
  EncoderProtocolOptions o;
  o.use_arrival_time = true;
  EncoderStreamDecoder d(o);
  std::vector<EncoderSample> out;
  d.Feed("9 1 1\n3 2 2\n1 3 3\n", 50.0, &out);  // sensor stamps ignored, even decreasing ones
  ASSERT_EQ(out.size(), 3u);
  EXPECT_DOUBLE_EQ(out[0].stamp, 50.0);
  EXPECT_GT(out[1].stamp, out[0].stamp);
  EXPECT_GT(out[2].stamp, out[1].stamp);
  EXPECT_LT(out[2].stamp, 50.0 + 1e-5);
  EXPECT_EQ(d.stats().non_monotonic, 0u);
}

// Issue 18 item 2: one far-future stamp must not kill the stream; it is rejected and counted.
TEST(EncoderStreamDecoder, FarFutureStampIsRejectedAndTheStreamGoesOn) {
  EncoderStreamDecoder d;
  std::vector<EncoderSample> out;
  d.Feed("10.00 100 100\n", 500.00, &out);
  d.Feed("1000010 10000 10000\n", 500.01, &out);
  for (int i = 1; i <= 20; ++i) {
    d.Feed(std::to_string(10.0 + 0.01 * i) + " " + std::to_string(100 + i) + " 100\n",
           500.0 + 0.01 * i, &out);
  }
  ASSERT_EQ(out.size(), 21u);
  EXPECT_NEAR(out.back().stamp, 10.20, 1e-9);
  EXPECT_EQ(d.stats().stamp_jumps, 1u);
  EXPECT_EQ(d.stats().non_monotonic, 0u);
  EXPECT_EQ(d.stats().rejected(), 1u);
  EXPECT_EQ(d.stats().resyncs, 0u);
  EXPECT_NE(d.stats().last_error.find("jumps implausibly far ahead"), std::string::npos);
}

// A rebooted board restarts its clock at 0: after resync_after_lines consistent readings the
// decoder resyncs and the stamps continue the old time line by the receive clock.
TEST(EncoderStreamDecoder, RebootedClockResyncsAfterConsistentLines) {
  EncoderProtocolOptions o;
  o.resync_after_lines = 3;
  EncoderStreamDecoder d(o);
  std::vector<EncoderSample> out;
  for (int i = 0; i < 10; ++i) d.Feed(std::to_string(50.0 + 0.1 * i) + " 1 1\n", 0.1 * i, &out);
  ASSERT_EQ(out.size(), 10u);
  // Reboot at receive time 1.0: stamps 0.0, 0.1, 0.2, ...
  for (int i = 0; i < 6; ++i) {
    d.Feed(std::to_string(0.1 * i) + " 1 1\n", 1.0 + 0.1 * i, &out);
  }
  EXPECT_EQ(d.stats().non_monotonic, 2u);  // the first two, then the third resyncs
  EXPECT_EQ(d.stats().resyncs, 1u);
  ASSERT_EQ(out.size(), 14u);
  for (size_t i = 1; i < out.size(); ++i) EXPECT_GT(out[i].stamp, out[i - 1].stamp) << i;
  EXPECT_NEAR(out[10].stamp, 50.9 + 0.3, 1e-6);  // last accepted + receive time elapsed
  EXPECT_NEAR(out[13].stamp, 50.9 + 0.6, 1e-6);
}

// Inconsistent garbage stamps never resync: each restarts the run of candidates.
TEST(EncoderStreamDecoder, InconsistentBadStampsDoNotResync) {
  EncoderStreamDecoder d;
  std::vector<EncoderSample> out;
  d.Feed("100.0 1 1\n", 0.0, &out);
  const char* bad[] = {"5 1 1", "900000 1 1", "3 1 1", "800000 1 1", "1 1 1", "700000 1 1"};
  for (int i = 0; i < 6; ++i) d.Feed(std::string(bad[i]) + "\n", 0.01 * (i + 1), &out);
  d.Feed("100.1 2 2\n", 0.1, &out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(d.stats().resyncs, 0u);
  EXPECT_EQ(d.stats().rejected(), 6u);
}

}  // namespace
}  // namespace tofslam
