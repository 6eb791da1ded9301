// slam_offline --threads N (N >= 2): N worker threads that decode the run's depth frames ahead of
// the pipeline and do the frontend's PrepareFrame on them (ICP cloud and ICP points: the per-frame
// steps that depend on nothing but the frame), so the main thread only tracks, estimates and
// maps. Frames are handed over in order; the frontend's own function, so the results are
// identical to one thread. N workers beside the main thread keep every core busy when decoding
// is the larger half (7-Scenes' 640x480 PNGs), and wait on the queue when it is not.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "frontend/keyframe_frontend.h"
#include "sensors/io/run_reader.h"
#include "sensors/stage_timer.h"

namespace tofslam::pipeline {

class DepthPrefetcher {
 public:
  struct Item {
    DepthFrame frame;
    frontend::PreparedFrame prepared;
  };
  // The frontend's PrepareFrame (thread-safe), timing its stages into the StageTimes given.
  using Prepare = std::function<frontend::PreparedFrame(const DepthFrame&, StageTimes*)>;

  // Starts `workers` threads on depth frames 0, 1, ... of `run` (which must outlive this object),
  // at most `capacity` frames ahead of the consumer.
  DepthPrefetcher(const RunReader& run, Prepare prepare, int workers = 1, size_t capacity = 8);
  ~DepthPrefetcher();  // stops and joins the workers
  DepthPrefetcher(const DepthPrefetcher&) = delete;
  DepthPrefetcher& operator=(const DepthPrefetcher&) = delete;

  // Depth frame `index` (consumed in order 0, 1, ...): blocks until the worker has it; rethrows
  // the worker's error for that frame (a corrupt PNG), exactly where one thread would have thrown.
  Item Next(size_t index);
  // The workers' stage times (load_depth, PrepareFrame's) and the consumer's wait; after the last
  // Next().
  StageTimes times();

 private:
  struct Slot {
    Item item;
    std::exception_ptr error;
  };
  void Work();
  Slot Load(size_t index, StageTimes* times) const;

  const RunReader& run_;
  Prepare prepare_;
  size_t capacity_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::map<size_t, Slot> ready_;  // loaded frames not yet consumed, by index
  size_t next_consumed_ = 0;
  size_t next_to_load_ = 0;
  size_t end_ = 0;  // no frame from here on is loaded (the run's end, or after a failed frame)
  bool stop_ = false;
  StageTimes times_;  // guarded by mutex_
  std::vector<std::thread> workers_;
};

}  // namespace tofslam::pipeline
