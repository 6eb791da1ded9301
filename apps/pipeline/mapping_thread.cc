#include "apps/pipeline/mapping_thread.h"

#include <algorithm>
#include <chrono>
#include <exception>
#include <utility>

#include "apps/pipeline/slam_outputs.h"
#include "map/map_render.h"

namespace tofslam::pipeline {

MappingThread::MappingThread(MappingThreadOptions options)
    : options_(std::move(options)),
      map_(std::make_unique<map::ColorVoxelMap>(options_.map)),
      thread_([this] { Loop(); }) {}

void MappingThread::Push(int64_t keyframe_id, PointCloud cloud,
                         const Eigen::Isometry3d& T_world_cam) {
  std::unique_lock<std::mutex> lock(mu_);
  space_.wait(lock, [&] { return queue_.size() < options_.capacity; });
  Item item;
  item.keyframe_id = keyframe_id;
  item.cloud = std::move(cloud);
  item.T_world_cam = T_world_cam;
  queue_.push_back(std::move(item));
  max_depth_ = std::max(max_depth_, queue_.size());
  ready_.notify_all();
}

void MappingThread::Rebuild(std::map<int64_t, Eigen::Isometry3d> T_world_cam) {
  std::lock_guard<std::mutex> lock(mu_);
  Item item;
  item.rebuild = true;
  item.poses = std::move(T_world_cam);
  queue_.push_back(std::move(item));  // not bounded: one small request per correction
  ready_.notify_all();
}

void MappingThread::Join() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    done_ = true;
    ready_.notify_all();
  }
  if (thread_.joinable()) thread_.join();
}

size_t MappingThread::QueueDepth() {
  std::lock_guard<std::mutex> lock(mu_);
  return queue_.size();
}

// The next queued item; with nothing queued, a step of the rebuild in progress comes first.
bool MappingThread::Next(Item* item) {
  while (true) {
    {
      std::unique_lock<std::mutex> lock(mu_);
      if (!next_map_) ready_.wait(lock, [&] { return !queue_.empty() || done_; });
      if (!queue_.empty()) {
        *item = std::move(queue_.front());
        queue_.pop_front();
        space_.notify_all();
        return true;
      }
      if (!next_map_ && done_) return false;
    }
    RebuildStep();
  }
}

void MappingThread::Loop() {
  if (options_.view) {
    map_->SetChangeTracking(true);
    options_.view->PublishMapRebuilt({}, map_->config().resolution_m);
  }
  last_snapshot_ = std::chrono::steady_clock::now();
  Item item;
  while (Next(&item)) {
    if (item.rebuild) {
      StartRebuild(item.poses);
    } else {
      Insert(std::move(item));
    }
    MaybeSnapshot();
  }
}

void MappingThread::Insert(Item item) {
  map_->Insert(item.cloud, item.T_world_cam);
  if (options_.view) options_.view->PublishMapChanges(map_->TakeChanges());
  ++insertions_;
  positions_.push_back(item.T_world_cam.translation());
  if (!options_.keep_clouds) return;
  stored_[item.keyframe_id] = {frontend::CompactCloud(item.cloud, options_.rays), item.T_world_cam};
  if (next_map_) rebuild_todo_.insert(rebuild_todo_.begin(), item.keyframe_id);
}

void MappingThread::StartRebuild(const std::map<int64_t, Eigen::Isometry3d>& poses) {
  if (!options_.keep_clouds) return;  // nothing to rebuild from
  for (auto& [id, s] : stored_) {
    auto it = poses.find(id);
    if (it != poses.end()) s.T_world_cam = it->second;
  }
  next_map_ = std::make_unique<map::ColorVoxelMap>(options_.map);  // a newer one restarts
  rebuild_todo_.clear();
  for (auto it = stored_.rbegin(); it != stored_.rend(); ++it) rebuild_todo_.push_back(it->first);
}

// One keyframe into the map being rebuilt; the last one swaps it in.
void MappingThread::RebuildStep() {
  if (!rebuild_todo_.empty()) {
    const Stored& s = stored_.at(rebuild_todo_.back());
    rebuild_todo_.pop_back();
    next_map_->Insert(s.cloud.Expand(), s.T_world_cam);
    return;
  }
  map_ = std::move(next_map_);
  ++rebuilds_;
  positions_.clear();
  for (const auto& [id, s] : stored_) positions_.push_back(s.T_world_cam.translation());
  if (options_.view) {
    map_->SetChangeTracking(true);
    options_.view->PublishMapRebuilt(map_->OccupiedVoxelStates(), map_->config().resolution_m);
  }
}

void MappingThread::MaybeSnapshot() {
  if (!(options_.snapshot_every_s > 0) ||
      std::chrono::steady_clock::now() - last_snapshot_ <
          std::chrono::duration<double>(options_.snapshot_every_s)) {
    return;
  }
  last_snapshot_ = std::chrono::steady_clock::now();
  try {
    map::TrajectoryOverlay o;
    o.name = "camera";
    o.rgb = {230, 30, 30};
    o.positions_m = positions_;
    WriteMapSnapshot(options_.out_dir, *map_, {o}, options_.title);
    ++snapshots_;
  } catch (const std::exception& e) {
    error_ = e.what();
  }
}

}  // namespace tofslam::pipeline
