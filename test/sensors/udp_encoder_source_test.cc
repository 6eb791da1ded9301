// UdpEncoderSource over loopback only (127.0.0.1): datagrams with several lines, bad lines
// counted and skipped, Stop() ending a blocked Next(), a busy port giving a clear error.
#include "sensors/live/udp_encoder_source.h"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <thread>

#include "test/sensors/source_watchdog.h"

namespace tofslam {
namespace {

// Sends one datagram to 127.0.0.1:port.
void SendLoopback(int port, const std::string& payload) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const ssize_t n = ::sendto(fd, payload.data(), payload.size(), 0,
                             reinterpret_cast<const sockaddr*>(&addr), sizeof(addr));
  ::close(fd);
  ASSERT_EQ(n, static_cast<ssize_t>(payload.size()));
}

TEST(UdpEncoderSource, DecodesDatagramsWithSeveralLines) {
  UdpEncoderSource source("127.0.0.1", 0);
  ASSERT_GT(source.port(), 0);
  EXPECT_EQ(source.Name(), "udp:127.0.0.1:" + std::to_string(source.port()));
  EXPECT_TRUE(source.ProvidesEncoders());
  EXPECT_FALSE(source.ProvidesDepth());
  testing::SourceWatchdog watchdog(&source, 5.0);

  const double before = SteadyNowS();
  SendLoopback(source.port(), "1.0 10 11\n2.0 20 21");  // the datagram ends the last line
  SendLoopback(source.port(), "# comment\n1.5 0 0\n");  // does not increase: rejected
  SendLoopback(source.port(), "bad\n");
  SendLoopback(source.port(), "3.0 30 31 0.5\r\n");

  std::vector<SourceEvent> events;
  SourceEvent e;
  while (events.size() < 3 && source.Next(&e)) events.push_back(e);
  ASSERT_EQ(events.size(), 3u) << "watchdog fired: " << watchdog.fired();
  const double stamps[] = {1.0, 2.0, 3.0};
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(events[i].type, EventType::kEncoder);
    EXPECT_DOUBLE_EQ(events[i].stamp, stamps[i]);
    EXPECT_DOUBLE_EQ(events[i].encoder.stamp, stamps[i]);
    EXPECT_EQ(events[i].encoder.left_ticks, 10 * (i + 1));
    EXPECT_EQ(events[i].encoder.right_ticks, 10 * (i + 1) + 1);
    EXPECT_GE(events[i].arrival_wall_s, before);
    EXPECT_LE(events[i].arrival_wall_s, SteadyNowS());
  }
  EXPECT_TRUE(events[2].encoder.has_steering);
  EXPECT_DOUBLE_EQ(events[2].encoder.steering_rad, 0.5);
  const EncoderStreamStats stats = source.stats();
  EXPECT_EQ(stats.samples, 3u);
  EXPECT_EQ(stats.non_monotonic, 1u);
  EXPECT_EQ(stats.parse_errors, 1u);
  EXPECT_EQ(source.datagrams(), 4u);
}

TEST(UdpEncoderSource, OffsetIsApplied) {
  EncoderProtocolOptions o;
  o.time_offset_s = 0.5;
  UdpEncoderSource source("127.0.0.1", 0, o);
  testing::SourceWatchdog watchdog(&source, 5.0);
  SendLoopback(source.port(), "1.0 1 2\n");
  SourceEvent e;
  ASSERT_TRUE(source.Next(&e));
  EXPECT_DOUBLE_EQ(e.stamp, 1.5);
}

TEST(UdpEncoderSource, StopEndsABlockedNext) {
  UdpEncoderSource source("127.0.0.1", 0);
  std::atomic<bool> returned{false};
  bool result = true;
  std::thread reader([&] {
    SourceEvent e;
    result = source.Next(&e);
    returned = true;
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_FALSE(returned.load());  // nothing was sent
  const double t = SteadyNowS();
  source.Stop();
  reader.join();
  EXPECT_LT(SteadyNowS() - t, 1.0);  // bounded by the 50 ms poll; loose for slow CI
  EXPECT_FALSE(result);
}

TEST(UdpEncoderSource, BusyPortGivesAClearError) {
  UdpEncoderSource first("127.0.0.1", 0);
  try {
    UdpEncoderSource second("127.0.0.1", first.port());
    FAIL() << "binding a busy port succeeded";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(
        std::string(e.what()).find("udp: cannot bind 127.0.0.1:" + std::to_string(first.port())),
        std::string::npos)
        << e.what();
  }
  EXPECT_THROW(UdpEncoderSource("127.0.0.1", 70000), std::invalid_argument);
  EXPECT_THROW(UdpEncoderSource("robot.example", 0), std::invalid_argument);  // no DNS
}

}  // namespace
}  // namespace tofslam
