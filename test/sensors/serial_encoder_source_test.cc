// SerialEncoderSource on a pseudo-terminal (no hardware): lines split across writes, CRLF,
// hang-up ending the stream, Stop(), and clear errors for a missing device or a non-tty.
#include "sensors/live/serial_encoder_source.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <stdlib.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <thread>

#include "test/sensors/source_watchdog.h"
#include "test/sensors/test_run_fixture.h"

namespace tofslam {
namespace {

// The master side of a pty; the source opens slave_path().
class PseudoTerminal {
 public:
  PseudoTerminal() {
    master_ = ::posix_openpt(O_RDWR | O_NOCTTY);
    if (master_ < 0 || ::grantpt(master_) != 0 || ::unlockpt(master_) != 0) {
      throw std::runtime_error("cannot create a pseudo-terminal");
    }
    slave_path_ = ::ptsname(master_);
  }
  ~PseudoTerminal() { Close(); }
  const std::string& slave_path() const { return slave_path_; }
  void Write(const std::string& s) {
    ASSERT_EQ(::write(master_, s.data(), s.size()), static_cast<ssize_t>(s.size()));
  }
  void Close() {
    if (master_ >= 0) ::close(master_);
    master_ = -1;
  }

 private:
  int master_ = -1;
  std::string slave_path_;
};

TEST(SerialEncoderSource, ReadsLinesFromAPty) {
  PseudoTerminal pty;
  SerialEncoderSource source(pty.slave_path(), 115200);
  EXPECT_EQ(source.Name(), "serial:" + pty.slave_path() + "@115200");
  testing::SourceWatchdog watchdog(&source, 5.0);
  pty.Write("0.10 1 2\r\n0.20 3");  // the second line continues in the next write
  pty.Write(" 4 0.25\r\n# comment\r\n0.15 9 9\r\nnot a line\r\n0.30 5 6\n");
  std::vector<SourceEvent> events;
  SourceEvent e;
  while (events.size() < 3 && source.Next(&e)) events.push_back(e);
  ASSERT_EQ(events.size(), 3u) << "watchdog fired: " << watchdog.fired();
  EXPECT_DOUBLE_EQ(events[0].stamp, 0.10);
  EXPECT_EQ(events[0].encoder.left_ticks, 1);
  EXPECT_EQ(events[0].encoder.right_ticks, 2);
  EXPECT_DOUBLE_EQ(events[1].stamp, 0.20);
  EXPECT_EQ(events[1].encoder.right_ticks, 4);
  EXPECT_TRUE(events[1].encoder.has_steering);
  EXPECT_DOUBLE_EQ(events[1].encoder.steering_rad, 0.25);
  EXPECT_DOUBLE_EQ(events[2].stamp, 0.30);
  const EncoderStreamStats stats = source.stats();
  EXPECT_EQ(stats.samples, 3u);
  EXPECT_EQ(stats.non_monotonic, 1u);
  EXPECT_EQ(stats.parse_errors, 1u);
  EXPECT_TRUE(source.end_reason().empty());
}

TEST(SerialEncoderSource, HangUpEndsTheStream) {
  PseudoTerminal pty;
  SerialEncoderSource source(pty.slave_path(), 9600);
  testing::SourceWatchdog watchdog(&source, 5.0);
  pty.Write("1.0 1 1\n");
  SourceEvent e;
  ASSERT_TRUE(source.Next(&e));
  pty.Close();  // the device goes away
  EXPECT_FALSE(source.Next(&e));
  EXPECT_FALSE(watchdog.fired());
  EXPECT_NE(source.end_reason().find(pty.slave_path()), std::string::npos) << source.end_reason();
}

TEST(SerialEncoderSource, StopEndsABlockedNext) {
  PseudoTerminal pty;
  SerialEncoderSource source(pty.slave_path(), 115200);
  std::atomic<bool> returned{false};
  bool result = true;
  std::thread reader([&] {
    SourceEvent e;
    result = source.Next(&e);
    returned = true;
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_FALSE(returned.load());
  source.Stop();
  reader.join();
  EXPECT_FALSE(result);
}

TEST(SerialEncoderSource, ClearErrors) {
  const std::string missing = "/dev/ttyUSB_tofslam_missing";
  try {
    SerialEncoderSource source(missing, 115200);
    FAIL() << "opened a missing device";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()),
              "serial: cannot open " + missing + ": No such file or directory");
  }
  const std::string dir = testing::MakeTempDir("serial");
  const std::string file = dir + "/not_a_tty";
  testing::WriteAll(file, "1.0 1 1\n");
  try {
    SerialEncoderSource source(file, 115200);
    FAIL() << "a regular file was accepted as a serial port";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(file + " is not a serial port"), std::string::npos)
        << e.what();
  }
  std::filesystem::remove_all(dir);
  PseudoTerminal pty;
  EXPECT_THROW(SerialEncoderSource(pty.slave_path(), 12345), std::invalid_argument);
}

}  // namespace
}  // namespace tofslam
