// ReplaySource: the run's events in order with their payloads, pacing by the wall clock, Stop()
// interrupting a wait, and an invalid image surfacing as InputError without ending the replay.
#include "sensors/live/replay_source.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <thread>

#include "sensors/input_error.h"
#include "test/sensors/test_run_fixture.h"

namespace tofslam {
namespace {

using testing::WriteTinyRun;

TEST(ReplaySource, DeliversEveryEventInOrderWithPayloads) {
  const std::string dir = WriteTinyRun("replay-order");
  const RunReader run = RunReader::Open(dir);
  ReplaySource source(run, 0.0);
  EXPECT_TRUE(source.ProvidesEncoders());
  EXPECT_TRUE(source.ProvidesDepth());
  EXPECT_TRUE(source.ProvidesColor());
  EXPECT_EQ(source.Name(), "replay:" + dir);

  size_t n = 0, encoders = 0, depth = 0, color = 0;
  double last_stamp = -1.0, last_arrival = -1.0;
  SourceEvent e;
  while (source.Next(&e)) {
    ASSERT_LT(n, run.events().size());
    EXPECT_EQ(e.type, run.events()[n].type);
    EXPECT_DOUBLE_EQ(e.stamp, run.events()[n].stamp);
    EXPECT_GE(e.stamp, last_stamp);
    EXPECT_GE(e.arrival_wall_s, last_arrival);
    last_stamp = e.stamp;
    last_arrival = e.arrival_wall_s;
    switch (e.type) {
      case EventType::kEncoder:
        EXPECT_DOUBLE_EQ(e.encoder.stamp, e.stamp);
        EXPECT_EQ(e.encoder.left_ticks, static_cast<int64_t>(encoders) * 10);
        EXPECT_EQ(e.encoder.right_ticks, static_cast<int64_t>(encoders) * 11);
        ++encoders;
        break;
      case EventType::kOdometryPose:
        ADD_FAILURE() << "the run has no odometry_increments.txt";
        break;
      case EventType::kDepth:
        EXPECT_DOUBLE_EQ(e.depth.stamp, e.stamp);
        ASSERT_EQ(e.depth.depth.width, 8);
        ASSERT_EQ(e.depth.depth.height, 6);
        EXPECT_EQ(e.depth.depth.at(3, 2), 1000 + depth);
        EXPECT_EQ(e.depth.amplitude.at(0, 0), 100);
        ++depth;
        break;
      case EventType::kColor:
        EXPECT_DOUBLE_EQ(e.color.stamp, e.stamp);
        EXPECT_EQ(e.color.image.width, 8);
        ++color;
        break;
    }
    ++n;
  }
  EXPECT_EQ(n, run.events().size());
  EXPECT_EQ(encoders, 100u);
  EXPECT_EQ(depth, 10u);
  EXPECT_EQ(color, 10u);
  EXPECT_FALSE(source.Next(&e));  // stays at the end
  std::filesystem::remove_all(dir);
}

// At rate 10 the 1 s run takes about 0.1 s; each event is released no earlier than its schedule.
TEST(ReplaySource, PacesByTheWallClock) {
  const std::string dir = WriteTinyRun("replay-pace");
  const RunReader run = RunReader::Open(dir);
  ReplaySource source(run, 10.0);
  SourceEvent e;
  ASSERT_TRUE(source.Next(&e));
  const double first_arrival = e.arrival_wall_s;
  const double t0 = e.stamp;
  double last_stamp = e.stamp;
  size_t n = 1;
  while (source.Next(&e)) {
    ++n;
    EXPECT_GE(e.stamp, last_stamp);
    last_stamp = e.stamp;
    // The release schedule is exact; the actual return is never before it.
    EXPECT_NEAR(e.arrival_wall_s - first_arrival, (e.stamp - t0) / 10.0, 1e-6);
    EXPECT_GE(SteadyNowS() + 1e-9, e.arrival_wall_s);
  }
  EXPECT_EQ(n, run.events().size());
  const double elapsed = SteadyNowS() - first_arrival;
  EXPECT_GE(elapsed, (run.EndStamp() - run.StartStamp()) / 10.0 - 1e-3);
  std::filesystem::remove_all(dir);
}

TEST(ReplaySource, StopInterruptsAWait) {
  const std::string dir = WriteTinyRun("replay-stop");
  const RunReader run = RunReader::Open(dir);
  ReplaySource source(run, 0.001);  // 1 s of run = 1000 s of wall time
  SourceEvent e;
  ASSERT_TRUE(source.Next(&e));  // the first event is released at once
  std::thread stopper([&source] {
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    source.Stop();
  });
  const double t = SteadyNowS();
  EXPECT_FALSE(source.Next(&e));  // the second event is due in 10 s
  const double waited = SteadyNowS() - t;
  stopper.join();
  EXPECT_LT(waited, 5.0);  // returned because of Stop(), not the schedule
  EXPECT_FALSE(source.Next(&e));
  std::filesystem::remove_all(dir);
}

TEST(ReplaySource, InvalidImageThrowsAndReplayGoesOn) {
  const std::string dir = WriteTinyRun("replay-bad");
  const RunReader run = RunReader::Open(dir);
  // Corrupt the third depth image after the run was validated (as a disk error would).
  const std::string bad = run.depth()[2].path;
  testing::WriteAll(bad, "not a png");
  ReplaySource source(run, 0.0);
  SourceEvent e;
  size_t depth = 0, errors = 0, events = 0;
  for (size_t guard = 0; guard < 1000; ++guard) {
    try {
      if (!source.Next(&e)) break;
      ++events;
      if (e.type == EventType::kDepth) ++depth;
    } catch (const InputError& err) {
      ++errors;
      EXPECT_EQ(err.file(), run.depth()[2].list_file);
      EXPECT_EQ(err.line(), run.depth()[2].line);
      EXPECT_NE(std::string(err.what()).find("depth.txt"), std::string::npos) << err.what();
    }
  }
  EXPECT_EQ(errors, 1u);
  EXPECT_EQ(depth, 9u);
  EXPECT_EQ(events, run.events().size() - 1);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace tofslam
