// The Source interface and the spec factory: each accepted form opens the right source, malformed
// and unknown specs are rejected with the accepted forms, devices that are absent say so.
#include "sensors/live/source.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "sensors/input_error.h"
#include "sensors/live/replay_source.h"
#include "sensors/live/source_factory.h"
#include "sensors/live/udp_encoder_source.h"
#include "test/sensors/openni2_lsan_suppressions.h"
#include "test/sensors/test_run_fixture.h"

namespace tofslam {
namespace {

std::string ErrorOf(const std::string& spec, const SourceOptions& options = {}) {
  try {
    OpenSource(spec, options);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(SteadyNowS, IsMonotonic) {
  double last = SteadyNowS();
  for (int i = 0; i < 1000; ++i) {
    const double now = SteadyNowS();
    ASSERT_GE(now, last);
    last = now;
  }
  EXPECT_GT(last, 0.0);
}

TEST(OpenSource, ReplayThroughTheInterface) {
  const std::string dir = testing::WriteTinyRun("factory-replay");
  SourceOptions options;
  options.rate = 0.0;
  std::unique_ptr<Source> source = OpenSource("replay:" + dir, options);
  ASSERT_NE(source, nullptr);
  auto* replay = dynamic_cast<ReplaySource*>(source.get());
  ASSERT_NE(replay, nullptr);
  EXPECT_EQ(replay->rate(), 0.0);
  EXPECT_EQ(replay->run().dir(), dir);
  EXPECT_TRUE(source->ProvidesDepth());
  size_t n = 0;
  SourceEvent e;
  while (source->Next(&e)) ++n;
  EXPECT_EQ(n, 120u);  // 100 encoder samples, 10 depth frames, 10 colour images
  std::filesystem::remove_all(dir);
}

TEST(OpenSource, ReplayOfAMissingRunIsAnInputError) {
  EXPECT_THROW(OpenSource("replay:/nonexistent/tofslam_run"), InputError);
}

TEST(OpenSource, UdpForms) {
  std::unique_ptr<Source> source = OpenSource("udp:127.0.0.1:0");
  auto* udp = dynamic_cast<UdpEncoderSource*>(source.get());
  ASSERT_NE(udp, nullptr);
  EXPECT_GT(udp->port(), 0);
  EXPECT_TRUE(source->ProvidesEncoders());
  EXPECT_NE(ErrorOf("udp:notaport").find("port 'notaport' is not an integer in 0..65535"),
            std::string::npos);
  EXPECT_NE(ErrorOf("udp:127.0.0.1:99999").find("is not an integer in 0..65535"),
            std::string::npos);
  EXPECT_NE(ErrorOf("udp:").find("udp needs a port"), std::string::npos);
}

TEST(OpenSource, SerialForms) {
  EXPECT_EQ(ErrorOf("serial:/dev/ttyUSB_tofslam_missing@57600"),
            "serial: cannot open /dev/ttyUSB_tofslam_missing: No such file or directory");
  EXPECT_EQ(ErrorOf("serial:/dev/ttyUSB_tofslam_missing"),
            "serial: cannot open /dev/ttyUSB_tofslam_missing: No such file or directory");
  EXPECT_NE(ErrorOf("serial:/dev/ttyUSB0@fast").find("baud rate 'fast'"), std::string::npos);
  EXPECT_NE(ErrorOf("serial:").find("serial needs a device path"), std::string::npos);
}

TEST(OpenSource, DevicesThatAreAbsent) {
  const std::string openni = ErrorOf("openni2");
  if (OpenNI2Available()) {
    if (openni.empty()) GTEST_SKIP() << "an OpenNI2 device is connected";
    EXPECT_EQ(openni.rfind("openni2: no device found (", 0), 0u) << openni;
  } else {
    EXPECT_NE(openni.find("built without OpenNI2"), std::string::npos) << openni;
  }
  EXPECT_EQ(ErrorOf("v4l2:/dev/video_tofslam_missing")
                .rfind("v4l2: cannot open /dev/video_tofslam_missing (", 0),
            0u);
  EXPECT_NE(ErrorOf("v4l2:").find("v4l2 needs a device path or index"), std::string::npos);
}

TEST(OpenSource, SimIsLeftToTheCaller) { EXPECT_EQ(OpenSource("sim:corridor_loop"), nullptr); }

TEST(OpenSource, UnknownSpecListsTheAcceptedForms) {
  for (const char* spec : {"bogus:x", "", "replay", "openni", "/some/run"}) {
    try {
      OpenSource(spec);
      FAIL() << spec;
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("unknown source"), std::string::npos) << what;
      for (const char* form : {"replay:RUN", "udp:PORT", "serial:PATH[@BAUD]",
                               "openni2 | openni2:URI", "v4l2:/dev/videoN", "sim:SCENARIO"}) {
        EXPECT_NE(what.find(form), std::string::npos) << form << " missing in: " << what;
      }
    }
  }
}

TEST(OpenSource, InvalidOptionsAreRejected) {
  SourceOptions o;
  o.encoder.use_arrival_time = true;
  o.encoder.align_to_arrival = true;
  EXPECT_THROW(OpenSource("udp:127.0.0.1:0", o), std::invalid_argument);
}

}  // namespace
}  // namespace tofslam
