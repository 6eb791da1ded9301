// SerialWorker: jobs run in the order posted, on one thread other than the caller's; a job's
// error reaches the caller and stops the jobs after it; destruction with jobs queued returns.
#include "apps/pipeline/serial_worker.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

namespace tofslam::pipeline {
namespace {

TEST(SerialWorker, RunsJobsInOrderOnItsOwnThread) {
  std::vector<int> order;
  std::vector<std::thread::id> ids;
  SerialWorker worker("test", 2);  // a small queue: Post blocks and resumes
  for (int i = 0; i < 200; ++i) {
    worker.Post([&order, &ids, i] {
      order.push_back(i);
      ids.push_back(std::this_thread::get_id());
    });
  }
  worker.Drain();
  ASSERT_EQ(order.size(), 200u);
  for (int i = 0; i < 200; ++i) EXPECT_EQ(order[i], i);
  for (const std::thread::id& id : ids) {
    EXPECT_EQ(id, ids.front());
    EXPECT_NE(id, std::this_thread::get_id());
  }
}

TEST(SerialWorker, AJobsErrorReachesTheCallerAndStopsTheRest) {
  SerialWorker worker("test");
  std::atomic<int> ran{0};
  worker.Post([&] { ++ran; });
  worker.Post([] { throw std::runtime_error("corrupt keyframe 7"); });
  try {
    // The error reaches the caller at its next Post() or Drain(), whichever comes first after
    // the failing job ran: either may throw.
    worker.Post([&] { ran += 100; });
    worker.Drain();
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "corrupt keyframe 7");
  }
  EXPECT_EQ(ran.load(), 1);
  // And every later call fails the same way, without running anything.
  EXPECT_THROW(worker.Post([&] { ran += 1000; }), std::runtime_error);
  EXPECT_THROW(worker.Drain(), std::runtime_error);
  EXPECT_EQ(ran.load(), 1);
}

TEST(SerialWorker, DestructionDropsQueuedJobsAndReturns) {
  std::atomic<int> ran{0};
  std::atomic<bool> posted{false};
  {
    SerialWorker worker("test", 100);
    worker.Post([&] {
      while (!posted.load()) std::this_thread::yield();  // however slowly the posts go
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      ++ran;
    });
    for (int i = 0; i < 50; ++i) worker.Post([&] { ++ran; });
    posted = true;
  }  // while the first job sleeps: the 50 behind it never run
  EXPECT_LE(ran.load(), 1);
}

}  // namespace
}  // namespace tofslam::pipeline
