// slam_live's mapping thread: inserts finalized keyframe clouds into the live map, writes
// snapshots, and after a loop closure rebuilds the map from the stored keyframe clouds at their
// corrected poses (issue 20 item 3). The clouds are kept compact (frontend/compact_cloud.h). A
// rebuild goes into a second map one keyframe at a time, only while no new cloud waits, and
// replaces the live map (and the view's) when done, so it never holds up the pipeline; a newer
// correction restarts it. The queue is bounded: when it is full the pipeline waits (it then falls
// behind and drops depth frames at its input instead of losing map content or growing memory).
#pragma once

#include <Eigen/Geometry>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "apps/view/view_hub.h"
#include "frontend/compact_cloud.h"
#include "map/color_voxel_map.h"
#include "sensors/point_cloud.h"

namespace tofslam::pipeline {

struct MappingThreadOptions {
  map::VoxelMapConfig map;
  size_t capacity = 8;            // keyframe clouds waiting
  double snapshot_every_s = 0.0;  // map snapshots to out_dir (0: none)
  std::string out_dir, title;
  view::ViewHub* view = nullptr;
  std::shared_ptr<const frontend::CompactCloud::Rays> rays;  // of the map clouds' grid
  bool keep_clouds = true;  // for rebuilds (false: no loop closing, nothing to rebuild)
};

class MappingThread {
 public:
  explicit MappingThread(MappingThreadOptions options);
  ~MappingThread() { Join(); }

  // A finalized keyframe's cloud (camera frame) at T_world_cam; waits while the queue is full.
  void Push(int64_t keyframe_id, PointCloud cloud, const Eigen::Isometry3d& T_world_cam);
  // Corrected poses (T_world_cam by keyframe; others keep theirs): the map is rebuilt.
  void Rebuild(std::map<int64_t, Eigen::Isometry3d> T_world_cam);
  // Inserts what is queued, completes a pending rebuild, and stops.
  void Join();

  // After Join():
  const map::ColorVoxelMap& map() const { return *map_; }
  size_t QueueDepth();
  size_t max_depth() const { return max_depth_; }
  size_t insertions() const { return insertions_; }
  size_t rebuilds() const { return rebuilds_; }
  size_t snapshots() const { return snapshots_; }
  const std::string& error() const { return error_; }

 private:
  struct Item {
    int64_t keyframe_id = 0;
    PointCloud cloud;
    Eigen::Isometry3d T_world_cam = Eigen::Isometry3d::Identity();
    bool rebuild = false;  // a correction: poses_ holds the new poses
    std::map<int64_t, Eigen::Isometry3d> poses;
  };
  struct Stored {
    frontend::CompactCloud cloud;
    Eigen::Isometry3d T_world_cam;
  };
  void Loop();
  bool Next(Item* item);  // false: stop
  void Insert(Item item);
  void StartRebuild(const std::map<int64_t, Eigen::Isometry3d>& poses);
  void RebuildStep();
  void MaybeSnapshot();

  MappingThreadOptions options_;
  std::unique_ptr<map::ColorVoxelMap> map_, next_map_;  // next_map_: a rebuild in progress
  std::map<int64_t, Stored> stored_;
  std::vector<int64_t> rebuild_todo_;  // keyframes still to insert into next_map_ (reversed)
  std::mutex mu_;
  std::condition_variable ready_, space_;
  std::deque<Item> queue_;
  bool done_ = false;
  size_t max_depth_ = 0, insertions_ = 0, rebuilds_ = 0, snapshots_ = 0;
  std::vector<Eigen::Vector3d> positions_;
  std::chrono::steady_clock::time_point last_snapshot_;
  std::string error_;
  std::thread thread_;
};

}  // namespace tofslam::pipeline
