// Test helper: stops a Source after a deadline, so that a test whose data never arrives fails
// instead of hanging in Next().
#pragma once

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "sensors/live/source.h"

namespace tofslam::testing {

class SourceWatchdog {
 public:
  SourceWatchdog(Source* source, double seconds)
      : thread_([this, source, seconds] {
          std::unique_lock<std::mutex> lock(mutex_);
          if (!done_cv_.wait_for(lock, std::chrono::duration<double>(seconds),
                                 [this] { return done_; })) {
            fired_ = true;
            source->Stop();
          }
        }) {}
  ~SourceWatchdog() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_ = true;
    }
    done_cv_.notify_all();
    thread_.join();
  }
  bool fired() {
    std::lock_guard<std::mutex> lock(mutex_);
    return fired_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable done_cv_;
  bool done_ = false;
  bool fired_ = false;
  std::thread thread_;
};

}  // namespace tofslam::testing
