// The live view's state and its clients' queues, independent of the transport (view_server.h):
// the SLAM threads publish (map changes, poses, keyframes, images, tags, status) and never wait
// for a client; each client's transport thread pulls its messages. Every client queue is bounded
// in bytes: a client that falls behind loses its backlog and gets one fresh snapshot instead.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "map/color_voxel_map.h"
#include "sensors/image.h"
#include "sensors/io/tum_io.h"
#include "sensors/landmark_map.h"

namespace tofslam::view {

struct ViewHubConfig {
  size_t client_queue_bytes = 8u << 20;  // per client, beyond it: backlog dropped, resnapshot
  double image_period_s = 0.5;           // colour image at most this often (2 Hz)
  int image_max_width_px = 320;          // downscaled by an integer factor to at most this width
  int jpeg_quality = 70;                 // 0..100
  double status_period_s = 1.0;

  std::string Validate() const;  // empty when valid, else names the first bad field
};

// One message for one client: the payload is shared between clients.
struct ViewMessage {
  bool binary = false;
  std::shared_ptr<const std::string> data;
};

struct ViewStatus {
  double frames_per_s = 0.0;
  double latency_ms = 0.0;
  int64_t frames = 0;
  int64_t dropped = 0;
  int64_t rejections = 0;
  int64_t loop_closures = 0;
  int64_t keyframes = 0;
};

class ViewHub {
 public:
  // `info` goes into the hello message (server name, camera intrinsics, T_base_cam, ...).
  ViewHub(const ViewHubConfig& config, nlohmann::json info);

  // --- Publishing: any thread, never blocks on a client. ---
  // The states TakeChanges reported after one insertion: diffed against what clients hold.
  void PublishMapChanges(const std::vector<map::VoxelState>& changes);
  // The map was rebuilt (loop correction, or a map loaded from file): every client is resynced.
  void PublishMapRebuilt(const std::vector<map::VoxelState>& occupied, double resolution_m);
  void PublishPose(double stamp_s, const Eigen::Isometry3d& T_world_base,
                   const std::optional<Eigen::Matrix<double, 6, 6>>& covariance = std::nullopt);
  void PublishTrajectory(const std::vector<StampedPose>& keyframes);  // T_world_base per keyframe
  // Returns whether the image was used (false: within image_period_s of the last one).
  bool PublishImage(double stamp_s, const ImageRgb8& image);
  void PublishTags(const LandmarkMap& known, const std::map<int, double>& last_seen_s,
                   const std::map<int, Eigen::Isometry3d>& observed_T_world_tag);
  void PublishStatus(const ViewStatus& status);
  // Tells clients the source has ended (the map is final).
  void PublishEnd();

  // --- Clients: transport threads. ---
  int AddClient();  // the client's first messages will be a full snapshot
  void RemoveClient(int id);
  // The client's next message, waiting at most timeout_s; false on timeout or an unknown id.
  bool Next(int id, double timeout_s, ViewMessage* out);
  // Wakes every waiting Next (the server is stopping).
  void Shutdown();
  bool IsShutdown() const;

  size_t ClientCount() const;
  size_t OccupiedVoxels() const;
  size_t Resnapshots() const;  // snapshots sent because a client fell behind
  size_t QueuedBytes(int id) const;
  const ViewHubConfig& config() const { return config_; }

 private:
  struct Client {
    std::vector<ViewMessage> queue;  // FIFO: read from `head`
    size_t head = 0;
    size_t bytes = 0;
    bool needs_snapshot = true;
    uint64_t generation = 0;  // of its last snapshot request
    size_t initial_left = 0;  // messages at the queue's head that are the snapshot set (their
                              // bytes are not counted against the bound)
  };
  // What a new client is sent first, copied under the lock and encoded outside it.
  struct StateCopy {
    nlohmann::json hello;
    double resolution_m = 0.0;
    uint32_t map_seq = 0;
    std::vector<std::pair<uint64_t, uint32_t>> voxels;
    std::vector<StampedPose> trajectory;
    std::vector<ViewMessage> latest;  // tags, status, pose, image, end
  };
  void Broadcast(const ViewMessage& m);         // mu_ held
  void BroadcastText(const nlohmann::json& j);  // mu_ held
  StateCopy CopyState() const;                  // mu_ held
  static std::vector<ViewMessage> InitialMessages(const StateCopy& state);
  static ViewMessage Text(const nlohmann::json& j);

  ViewHubConfig config_;
  nlohmann::json info_;
  mutable std::mutex mu_;
  std::condition_variable ready_;
  bool shutdown_ = false;
  int next_id_ = 1;
  std::map<int, Client> clients_;
  size_t resnapshots_ = 0;

  double resolution_m_ = 0.05;
  uint32_t map_seq_ = 0;
  // What clients hold: packed key + packed colour in a dense array (a snapshot copies it with
  // one memcpy-like pass under the lock), and each key's slot in it.
  std::vector<std::pair<uint64_t, uint32_t>> voxels_;
  std::unordered_map<uint64_t, size_t> voxel_slot_;
  std::vector<StampedPose> trajectory_;
  std::optional<ViewMessage> last_pose_, last_image_, last_tags_, last_status_, end_;
  double last_image_wall_s_ = -1e300;
};

}  // namespace tofslam::view
