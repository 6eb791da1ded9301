// slam_offline --threads 2: a worker thread that decodes the run's depth frames ahead of the
// pipeline and computes their ICP clouds (the two per-frame steps that depend on nothing but the
// frame), so the main thread only tracks, estimates and maps. Same clouds as the frontend's own
// (same function, same config), so the results are identical to one thread.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>

#include "frontend/depth_to_cloud.h"
#include "sensors/run_reader.h"
#include "sensors/stage_timer.h"

namespace tofslam::pipeline {

class DepthPrefetcher {
 public:
  struct Item {
    DepthFrame frame;
    std::shared_ptr<const PointCloud> icp_cloud;
  };

  // Starts the worker on depth frames 0, 1, ... of `run` (which must outlive this object), at
  // most `capacity` frames ahead of the consumer.
  DepthPrefetcher(const RunReader& run, const frontend::DepthToCloudConfig& cloud_config,
                  size_t capacity = 8);
  ~DepthPrefetcher();  // stops and joins the worker
  DepthPrefetcher(const DepthPrefetcher&) = delete;
  DepthPrefetcher& operator=(const DepthPrefetcher&) = delete;

  // Depth frame `index` (consumed in order 0, 1, ...): blocks until the worker has it; rethrows
  // the worker's error for that frame (a corrupt PNG), exactly where one thread would have thrown.
  Item Next(size_t index);
  // The worker's stage times (load_depth, cloud) and the consumer's wait; after the last Next().
  StageTimes times();

 private:
  struct Slot {
    Item item;
    std::exception_ptr error;
  };
  void Work();

  const RunReader& run_;
  frontend::DepthToCloudConfig cloud_config_;
  size_t capacity_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Slot> ready_;  // frames next_consumed_, next_consumed_ + 1, ...
  size_t next_consumed_ = 0;
  bool stop_ = false;
  StageTimes times_;  // guarded by mutex_
  std::thread worker_;
};

}  // namespace tofslam::pipeline
