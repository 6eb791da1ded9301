// The serial worker: a bounded job queue drained by one thread.
#include "apps/pipeline/serial_worker.h"

#include <algorithm>
#include <utility>

#include "apps/pipeline/thread_priority.h"

namespace tofslam::pipeline {

SerialWorker::SerialWorker(std::string name, size_t capacity)
    : name_(std::move(name)),
      capacity_(std::max<size_t>(capacity, 1)),
      thread_([this] { Run(); }) {}

SerialWorker::~SerialWorker() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
    jobs_.clear();
  }
  changed_.notify_all();
  thread_.join();
}

// The error stays: every later call fails the same way.
void SerialWorker::RethrowLocked() {
  if (error_) std::rethrow_exception(error_);
}

void SerialWorker::Post(std::function<void()> job) {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return jobs_.size() < capacity_ || error_; });
  RethrowLocked();
  jobs_.push_back(std::move(job));
  changed_.notify_all();
}

void SerialWorker::Drain() {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return (jobs_.empty() && !busy_) || error_; });
  RethrowLocked();
}

void SerialWorker::Run() {
  ConfigureHelperThread(name_);
  std::unique_lock<std::mutex> lock(mutex_);
  while (true) {
    changed_.wait(lock, [&] { return stop_ || !jobs_.empty(); });
    if (stop_) return;
    std::function<void()> job = std::move(jobs_.front());
    jobs_.pop_front();
    busy_ = true;
    lock.unlock();
    std::exception_ptr error;
    try {
      job();
    } catch (...) {
      error = std::current_exception();
    }
    lock.lock();
    busy_ = false;
    if (error) {
      error_ = error;
      jobs_.clear();  // what follows a failed job would run on a broken state
    }
    changed_.notify_all();
  }
}

}  // namespace tofslam::pipeline
