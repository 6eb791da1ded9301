#include "apps/view/view_hub.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "apps/view/view_protocol.h"
#include "sensors/io/jpeg_encoder.h"

namespace tofslam::view {

using json = nlohmann::json;

std::string ViewHubConfig::Validate() const {
  if (client_queue_bytes < (64u << 10)) return "client_queue_bytes must be >= 65536";
  if (!(image_period_s > 0.0 && std::isfinite(image_period_s))) return "image_period_s must be > 0";
  if (image_max_width_px < 16 || image_max_width_px > 4096) {
    return "image_max_width_px must be in [16, 4096]";
  }
  if (jpeg_quality < 1 || jpeg_quality > 100) return "jpeg_quality must be in [1, 100]";
  if (!(status_period_s > 0.0)) return "status_period_s must be > 0";
  return {};
}

ViewHub::ViewHub(const ViewHubConfig& config, json info) : config_(config), info_(std::move(info)) {
  const std::string error = config.Validate();
  if (!error.empty()) throw std::invalid_argument("ViewHubConfig: " + error);
}

ViewMessage ViewHub::Text(const json& j) {
  return {false, std::make_shared<const std::string>(j.dump())};
}

void ViewHub::Broadcast(const ViewMessage& m) {
  for (auto& [id, c] : clients_) {
    if (c.needs_snapshot) continue;  // it will get the current state anyway
    if (c.bytes + m.data->size() > config_.client_queue_bytes) {
      // Fallen behind: its backlog is worth less than a fresh snapshot.
      c.queue.clear();
      c.head = 0;
      c.bytes = 0;
      c.initial_left = 0;
      c.needs_snapshot = true;
      ++resnapshots_;
      continue;
    }
    c.queue.push_back(m);
    c.bytes += m.data->size();
  }
  ready_.notify_all();
}

void ViewHub::BroadcastText(const json& j) { Broadcast(Text(j)); }

void ViewHub::PublishMapChanges(const std::vector<map::VoxelState>& changes) {
  std::vector<std::pair<uint64_t, uint32_t>> set;
  std::vector<uint64_t> freed;
  const double wall_s = WallNowS();
  std::lock_guard<std::mutex> lock(mu_);
  for (const map::VoxelState& s : changes) {
    const uint64_t key = PackKey(s.key);
    auto it = voxel_slot_.find(key);
    if (s.occupied) {
      const uint32_t color = PackColor(s);
      if (it != voxel_slot_.end()) {
        if (voxels_[it->second].second == color) continue;
        voxels_[it->second].second = color;
      } else {
        voxel_slot_.emplace(key, voxels_.size());
        voxels_.emplace_back(key, color);
      }
      set.emplace_back(key, color);
    } else if (it != voxel_slot_.end()) {
      // Swap-remove: the last voxel takes the freed slot.
      const size_t slot = it->second;
      voxel_slot_.erase(it);
      if (slot + 1 != voxels_.size()) {
        voxels_[slot] = voxels_.back();
        voxel_slot_[voxels_[slot].first] = slot;
      }
      voxels_.pop_back();
      freed.push_back(key);
    }
  }
  if (set.empty() && freed.empty()) return;
  ++map_seq_;
  Broadcast({true, std::make_shared<const std::string>(EncodeDelta(map_seq_, wall_s, set, freed))});
}

void ViewHub::PublishMapRebuilt(const std::vector<map::VoxelState>& occupied, double resolution_m) {
  std::vector<std::pair<uint64_t, uint32_t>> voxels;
  std::unordered_map<uint64_t, size_t> slots;
  voxels.reserve(occupied.size());
  slots.reserve(occupied.size());
  for (const map::VoxelState& s : occupied) {
    if (s.occupied && slots.emplace(PackKey(s.key), voxels.size()).second) {
      voxels.emplace_back(PackKey(s.key), PackColor(s));
    }
  }
  std::lock_guard<std::mutex> lock(mu_);
  voxels_.swap(voxels);
  voxel_slot_.swap(slots);
  resolution_m_ = resolution_m;
  ++map_seq_;
  for (auto& [id, c] : clients_) {
    c.queue.clear();
    c.head = 0;
    c.bytes = 0;
    c.initial_left = 0;
    c.needs_snapshot = true;
  }
  ready_.notify_all();
}

void ViewHub::PublishPose(double stamp_s, const Eigen::Isometry3d& T_world_base,
                          const std::optional<Eigen::Matrix<double, 6, 6>>& covariance) {
  const ViewMessage m = Text(PoseMessage(stamp_s, T_world_base, covariance));
  std::lock_guard<std::mutex> lock(mu_);
  last_pose_ = m;
  Broadcast(m);
}

void ViewHub::PublishTrajectory(const std::vector<StampedPose>& keyframes) {
  std::lock_guard<std::mutex> lock(mu_);
  size_t from = 0;  // first keyframe the clients hold differently (1 mm or another stamp)
  while (from < keyframes.size() && from < trajectory_.size() &&
         keyframes[from].stamp == trajectory_[from].stamp &&
         (keyframes[from].pose.translation() - trajectory_[from].pose.translation()).norm() <
             1e-3) {
    ++from;
  }
  if (from == keyframes.size() && keyframes.size() == trajectory_.size()) return;
  trajectory_ = keyframes;
  BroadcastText(TrajectoryMessage(from, keyframes));
}

bool ViewHub::PublishImage(double stamp_s, const ImageRgb8& image) {
  const double now = WallNowS();
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (now - last_image_wall_s_ < config_.image_period_s || image.empty()) return false;
    last_image_wall_s_ = now;
  }
  // Downscale by an integer factor (area average), then JPEG; outside the lock.
  const int factor =
      std::max(1, (image.width + config_.image_max_width_px - 1) / config_.image_max_width_px);
  const cv::Mat rgb(image.height, image.width, CV_8UC3, const_cast<uint8_t*>(image.data.data()));
  cv::Mat small;
  cv::resize(rgb, small, cv::Size(image.width / factor, image.height / factor), 0, 0,
             cv::INTER_AREA);
  std::vector<uint8_t> jpeg;
  try {
    jpeg = EncodeJpeg(small.data, small.cols, small.rows, JpegPixels::kRgb, config_.jpeg_quality);
  } catch (const std::exception&) {
    return false;
  }
  const ViewMessage m{true, std::make_shared<const std::string>(
                                EncodeImage(stamp_s, small.cols, small.rows, jpeg))};
  std::lock_guard<std::mutex> lock(mu_);
  last_image_ = m;
  Broadcast(m);
  return true;
}

void ViewHub::PublishTags(const LandmarkMap& known, const std::map<int, double>& last_seen_s,
                          const std::map<int, Eigen::Isometry3d>& observed_T_world_tag) {
  json tags = json::array();
  auto add = [&](int id, const Eigen::Isometry3d& T_world_tag, bool is_known, double size_m) {
    const Eigen::Vector3d p = T_world_tag.translation();
    const Eigen::Quaterniond q(T_world_tag.rotation());
    const auto seen = last_seen_s.find(id);
    tags.push_back({{"id", id},
                    {"p", {p.x(), p.y(), p.z()}},
                    {"q", {q.x(), q.y(), q.z(), q.w()}},
                    {"size_m", size_m},
                    {"known", is_known},
                    {"last_seen", seen == last_seen_s.end() ? json(nullptr) : json(seen->second)}});
  };
  for (const auto& [id, tag] : known.tags) add(id, tag.T_world_tag, true, tag.size_m);
  for (const auto& [id, T] : observed_T_world_tag) {
    if (known.Find(id) == nullptr) add(id, T, false, 0.16);
  }
  const ViewMessage m = Text({{"type", "tags"}, {"tags", tags}});
  std::lock_guard<std::mutex> lock(mu_);
  last_tags_ = m;
  Broadcast(m);
}

void ViewHub::PublishStatus(const ViewStatus& s) {
  std::lock_guard<std::mutex> lock(mu_);
  const ViewMessage m = Text({{"type", "status"},
                              {"wall_s", WallNowS()},
                              {"frames_per_s", s.frames_per_s},
                              {"latency_ms", s.latency_ms},
                              {"frames", s.frames},
                              {"dropped", s.dropped},
                              {"rejections", s.rejections},
                              {"loop_closures", s.loop_closures},
                              {"keyframes", s.keyframes},
                              {"voxels", voxels_.size()},
                              {"clients", clients_.size()}});
  last_status_ = m;
  Broadcast(m);
}

void ViewHub::PublishEnd() {
  std::lock_guard<std::mutex> lock(mu_);
  end_ = Text({{"type", "end"}, {"map_seq", map_seq_}, {"voxels", voxels_.size()}});
  Broadcast(*end_);
}

ViewHub::StateCopy ViewHub::CopyState() const {
  StateCopy s;
  s.hello = info_;
  s.hello["type"] = "hello";
  s.hello["protocol"] = kViewProtocolVersion;
  s.hello["resolution_m"] = resolution_m_;
  s.resolution_m = resolution_m_;
  s.map_seq = map_seq_;
  s.voxels = voxels_;
  s.trajectory = trajectory_;
  for (const auto* m : {&last_tags_, &last_status_, &last_pose_, &last_image_, &end_}) {
    if (*m) s.latest.push_back(**m);
  }
  return s;
}

std::vector<ViewMessage> ViewHub::InitialMessages(const StateCopy& state) {
  std::vector<ViewMessage> out;
  out.push_back(Text(state.hello));
  out.push_back({true, std::make_shared<const std::string>(
                           EncodeSnapshot(state.map_seq, state.resolution_m, state.voxels))});
  out.push_back(Text(TrajectoryMessage(0, state.trajectory)));
  out.insert(out.end(), state.latest.begin(), state.latest.end());
  return out;
}

int ViewHub::AddClient() {
  std::lock_guard<std::mutex> lock(mu_);
  const int id = next_id_++;
  clients_[id] = Client{};
  return id;
}

void ViewHub::RemoveClient(int id) {
  std::lock_guard<std::mutex> lock(mu_);
  clients_.erase(id);
}

bool ViewHub::Next(int id, double timeout_s, ViewMessage* out) {
  std::unique_lock<std::mutex> lock(mu_);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (true) {
    auto it = clients_.find(id);
    if (it == clients_.end() || shutdown_) return false;
    Client& c = it->second;
    if (c.needs_snapshot) {
      // The backlog is replaced by the current state: copied now (later messages queue behind
      // it), encoded without the lock so that publishers never wait for a snapshot.
      c.needs_snapshot = false;
      c.queue.clear();
      c.head = 0;
      c.bytes = 0;
      c.initial_left = 0;
      const uint64_t generation = ++c.generation;
      const StateCopy state = CopyState();
      lock.unlock();
      std::vector<ViewMessage> initial = InitialMessages(state);
      lock.lock();
      it = clients_.find(id);
      if (it == clients_.end()) return false;
      Client& again = it->second;
      if (again.generation != generation || again.needs_snapshot) continue;  // overtaken
      again.initial_left = initial.size();
      again.queue.insert(again.queue.begin() + static_cast<std::ptrdiff_t>(again.head),
                         std::make_move_iterator(initial.begin()),
                         std::make_move_iterator(initial.end()));
      continue;
    }
    if (c.head < c.queue.size()) {
      *out = std::move(c.queue[c.head++]);
      if (c.initial_left > 0) {
        --c.initial_left;
      } else {
        c.bytes -= std::min(c.bytes, out->data->size());
      }
      if (c.head == c.queue.size()) {
        c.queue.clear();
        c.head = 0;
      }
      return true;
    }
    if (ready_.wait_until(lock, deadline) == std::cv_status::timeout) return false;
  }
}

void ViewHub::Shutdown() {
  std::lock_guard<std::mutex> lock(mu_);
  shutdown_ = true;
  ready_.notify_all();
}

bool ViewHub::IsShutdown() const {
  std::lock_guard<std::mutex> lock(mu_);
  return shutdown_;
}

size_t ViewHub::ClientCount() const {
  std::lock_guard<std::mutex> lock(mu_);
  return clients_.size();
}
size_t ViewHub::OccupiedVoxels() const {
  std::lock_guard<std::mutex> lock(mu_);
  return voxels_.size();
}
size_t ViewHub::Resnapshots() const {
  std::lock_guard<std::mutex> lock(mu_);
  return resnapshots_;
}
size_t ViewHub::QueuedBytes(int id) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = clients_.find(id);
  return it == clients_.end() ? 0 : it->second.bytes;
}

}  // namespace tofslam::view
