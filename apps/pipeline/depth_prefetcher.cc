// The depth prefetch workers: load, prepare, hand over in order through a bounded queue.
#include "apps/pipeline/depth_prefetcher.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "apps/pipeline/thread_priority.h"

namespace tofslam::pipeline {

DepthPrefetcher::DepthPrefetcher(const RunReader& run, Prepare prepare, int workers,
                                 size_t capacity)
    : run_(run),
      prepare_(std::move(prepare)),
      capacity_(std::max<size_t>(capacity, 1)),
      end_(run.depth().size()) {
  for (int w = 0; w < std::max(workers, 1); ++w) workers_.emplace_back([this] { Work(); });
}

DepthPrefetcher::~DepthPrefetcher() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  for (std::thread& t : workers_) t.join();
}

DepthPrefetcher::Slot DepthPrefetcher::Load(size_t index, StageTimes* times) const {
  Slot slot;
  try {
    {
      ScopedStage s(times, "load_depth");
      slot.item.frame = run_.LoadDepthFrame(index);
    }
    slot.item.prepared = prepare_(slot.item.frame, times);
  } catch (...) {
    slot.error = std::current_exception();
  }
  return slot;
}

// Each worker claims the next frame within `capacity` of the consumer, loads it without the lock
// and files it under its index.
void DepthPrefetcher::Work() {
  ConfigureHelperThread("tofslam-decode");
  std::unique_lock<std::mutex> lock(mutex_);
  while (true) {
    changed_.wait(lock, [&] {
      return stop_ || next_to_load_ >= end_ || next_to_load_ < next_consumed_ + capacity_;
    });
    if (stop_ || next_to_load_ >= end_) return;
    const size_t index = next_to_load_++;
    lock.unlock();
    StageTimes local;
    Slot slot = Load(index, &local);
    lock.lock();
    times_.AddAll(local);
    if (slot.error) end_ = std::min(end_, index + 1);  // the consumer stops at this frame
    ready_.emplace(index, std::move(slot));
    changed_.notify_all();
  }
}

DepthPrefetcher::Item DepthPrefetcher::Next(size_t index) {
  ScopedStage wait(nullptr, "");
  std::unique_lock<std::mutex> lock(mutex_);
  if (index != next_consumed_ || index >= run_.depth().size()) {
    throw std::logic_error("DepthPrefetcher: frame " + std::to_string(index) + " asked, frame " +
                           std::to_string(next_consumed_) + " is next");
  }
  changed_.wait(lock, [&] { return ready_.count(index) > 0; });
  Slot slot = std::move(ready_.at(index));
  ready_.erase(index);
  ++next_consumed_;
  times_.Add("wait_depth", wait.ElapsedMs());
  changed_.notify_all();
  if (slot.error) std::rethrow_exception(slot.error);
  return std::move(slot.item);
}

StageTimes DepthPrefetcher::times() {
  std::lock_guard<std::mutex> lock(mutex_);
  return times_;
}

}  // namespace tofslam::pipeline
