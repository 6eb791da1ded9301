// One background thread that runs posted jobs one after another, in the order posted (slam_offline
// --threads 2: the keyframes' estimator, loop closing and map bookkeeping beside the frontend).
// Jobs run in order on one thread, so what they compute is what the caller would have computed
// running them itself. A job's exception is kept and rethrown to the caller at its next Post()
// or Drain() (and every
// later one); the jobs after it are dropped.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

namespace tofslam::pipeline {

class SerialWorker {
 public:
  // At most `capacity` jobs wait; Post() blocks beyond that (bounds what queued jobs hold). The
  // thread is a helper (apps/pipeline/thread_priority.h) called `name`.
  explicit SerialWorker(std::string name, size_t capacity = 8);
  ~SerialWorker();  // drops the jobs not started, waits for the running one, joins
  SerialWorker(const SerialWorker&) = delete;
  SerialWorker& operator=(const SerialWorker&) = delete;

  void Post(std::function<void()> job);
  // Blocks until every posted job has run; rethrows the first job error.
  void Drain();

 private:
  void Run();
  void RethrowLocked();

  std::string name_;
  size_t capacity_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<std::function<void()>> jobs_;
  bool busy_ = false;  // a job is running
  bool stop_ = false;
  std::exception_ptr error_;
  std::thread thread_;  // last: started once the members above exist
};

}  // namespace tofslam::pipeline
