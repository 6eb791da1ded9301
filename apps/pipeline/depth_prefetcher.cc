// The depth prefetch worker: load, cloud, hand over in order through a bounded queue.
#include "apps/pipeline/depth_prefetcher.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace tofslam::pipeline {

DepthPrefetcher::DepthPrefetcher(const RunReader& run,
                                 const frontend::DepthToCloudConfig& cloud_config, size_t capacity)
    : run_(run), cloud_config_(cloud_config), capacity_(std::max<size_t>(capacity, 1)) {
  worker_ = std::thread([this] { Work(); });
}

DepthPrefetcher::~DepthPrefetcher() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  worker_.join();
}

void DepthPrefetcher::Work() {
  StageTimes local;
  for (size_t i = 0; i < run_.depth().size(); ++i) {
    Slot slot;
    try {
      {
        ScopedStage s(&local, "load_depth");
        slot.item.frame = run_.LoadDepthFrame(i);
      }
      ScopedStage s(&local, "cloud");
      slot.item.icp_cloud = std::make_shared<const PointCloud>(
          frontend::DepthToCloud(slot.item.frame, run_.config().tof, cloud_config_));
    } catch (...) {
      slot.error = std::current_exception();
    }
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return stop_ || ready_.size() < capacity_; });
    if (stop_) break;
    for (const auto& [name, v] : local.samples())
      for (double ms : v) times_.Add(name, ms);
    local = StageTimes();
    const bool failed = static_cast<bool>(slot.error);
    ready_.push_back(std::move(slot));
    changed_.notify_all();
    if (failed) break;  // the consumer stops at this frame
  }
}

DepthPrefetcher::Item DepthPrefetcher::Next(size_t index) {
  ScopedStage wait(nullptr, "");
  std::unique_lock<std::mutex> lock(mutex_);
  if (index != next_consumed_ || index >= run_.depth().size()) {
    throw std::logic_error("DepthPrefetcher: frame " + std::to_string(index) + " asked, frame " +
                           std::to_string(next_consumed_) + " is next");
  }
  changed_.wait(lock, [&] { return !ready_.empty(); });
  Slot slot = std::move(ready_.front());
  ready_.pop_front();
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
