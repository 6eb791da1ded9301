// Device sources without hardware: the clear messages when no device is there, and the device
// clock mapping used for OpenNI2 stamps.
#include <gtest/gtest.h>

#include <random>

#include "sensors/live/device_clock.h"
#include "sensors/live/openni2_source.h"
#include "sensors/live/v4l2_color_source.h"
#include "test/sensors/openni2_lsan_suppressions.h"

namespace tofslam {
namespace {

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(OpenNI2Source, NoDeviceGivesAClearMessage) {
  if (!OpenNI2Available()) {
    EXPECT_EQ(
        ErrorOf([] { OpenNI2Source s; }),
        "openni2: tofslam was built without OpenNI2 (install libopenni2-dev and reconfigure)");
    return;
  }
  const std::string error = ErrorOf([] { OpenNI2Source s; });
  if (error.empty()) GTEST_SKIP() << "an OpenNI2 device is connected";
  EXPECT_EQ(error.rfind("openni2: no device found (", 0), 0u) << error;
}

TEST(OpenNI2Source, MissingRecordingGivesAClearMessage) {
  if (!OpenNI2Available()) GTEST_SKIP() << "built without OpenNI2";
  OpenNI2Options o;
  o.uri = "/nonexistent/tofslam_missing.oni";
  const std::string error = ErrorOf([&o] { OpenNI2Source s(o); });
  EXPECT_EQ(
      error.rfind("openni2: no device found (cannot open '/nonexistent/tofslam_missing.oni'", 0),
      0u)
      << error;
}

TEST(V4l2ColorSource, MissingDeviceGivesAClearMessage) {
  const std::string path = "/dev/video_tofslam_missing";
  const std::string error = ErrorOf([&path] { V4l2ColorSource s(path); });
  EXPECT_EQ(error.rfind("v4l2: cannot open " + path + " (", 0), 0u) << error;
  const std::string by_index = ErrorOf([] { V4l2ColorSource s("63"); });
  EXPECT_EQ(by_index.rfind("v4l2: cannot open /dev/video63 (index 63) (", 0), 0u) << by_index;
  V4l2ColorOptions bad;
  bad.buffer_frames = 0;
  EXPECT_THROW(V4l2ColorSource(path, bad), std::invalid_argument);
}

// Frames taken every 33 ms on a device clock offset by 1000 s, delivered with 2..12 ms of
// random delay: the mapping lands within the minimum delay of the truth and never after arrival.
TEST(DeviceClockMapper, RecoversTheOffsetFromTheFastestFrames) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> delay(0.002, 0.012);
  DeviceClockMapper clock;
  const double device_to_steady = 1000.0;
  double worst_late = 0.0;
  for (int i = 0; i < 300; ++i) {
    const double device_s = 5.0 + i * 0.033;
    const double taken_steady = device_s + device_to_steady;
    const double arrival = taken_steady + delay(rng);
    const double mapped = clock.Map(device_s, arrival);
    EXPECT_LE(mapped, arrival + 1e-12);
    if (i >= 100) worst_late = std::max(worst_late, mapped - taken_steady);
  }
  // After some frames the offset is within ~the minimum delay (2 ms) plus a little jitter.
  EXPECT_GT(worst_late, 0.0);
  EXPECT_LT(worst_late, 0.0035);
}

// A device clock running 50 ppm slow is followed (the offset may rise by 100 ppm).
TEST(DeviceClockMapper, FollowsASlowDeviceClock) {
  DeviceClockMapper clock;
  double mapped = 0.0, truth = 0.0;
  for (int i = 0; i <= 36000; ++i) {  // one hour at 10 Hz
    truth = 100.0 + i * 0.1;          // steady time the frame was taken
    const double device_s = truth * (1.0 - 50e-6);
    mapped = clock.Map(device_s, truth + 0.003);
  }
  EXPECT_NEAR(mapped, truth + 0.003, 0.01);  // without the leak it would lag by 0.18 s
}

}  // namespace
}  // namespace tofslam
