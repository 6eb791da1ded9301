#include "apps/pipeline/live_runner.h"

#include <arpa/inet.h>
#include <netdb.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <deque>
#include <filesystem>
#include <map>
#include <mutex>
#include <thread>

#include "apps/pipeline/output_set.h"
#include "apps/pipeline/slam_outputs.h"
#include "apps/pipeline/slam_pipeline.h"
#include "apps/pipeline/view_feed.h"
#include "map/color_voxel_map.h"
#include "map/map_render.h"
#include "sensors/atomic_file.h"
#include "sensors/encoder_ticks.h"
#include "sensors/input_error.h"
#include "sensors/run_writer.h"

namespace tofslam::pipeline {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

// Events of one source waiting for the pipeline. Depth and colour frames beyond the capacity
// are dropped (oldest first); encoder samples never are: the producer waits instead.
struct SourceQueue {
  std::deque<SourceEvent> events;
  size_t depth = 0, color = 0;
  bool finished = false;
  std::string error;
};

class InputQueues {
 public:
  InputQueues(size_t n, size_t depth_cap, size_t color_cap)
      : queues_(n), depth_cap_(depth_cap), color_cap_(color_cap) {}

  void Push(size_t i, SourceEvent e) {
    std::unique_lock<std::mutex> lock(mu_);
    SourceQueue& q = queues_[i];
    if (e.type == EventType::kEncoder || e.type == EventType::kOdometryPose) {
      space_.wait(lock, [&] { return q.events.size() < kMaxEncoderBacklog || closing_; });
    } else {
      const bool is_depth = e.type == EventType::kDepth;
      size_t& count = is_depth ? q.depth : q.color;
      if (count >= (is_depth ? depth_cap_ : color_cap_)) {
        for (auto it = q.events.begin(); it != q.events.end(); ++it) {
          if (it->type == e.type) {
            q.events.erase(it);
            --count;
            ++(is_depth ? dropped_depth_ : dropped_color_);
            break;
          }
        }
      }
      ++count;
    }
    q.events.push_back(std::move(e));
    ready_.notify_all();
  }

  void Finish(size_t i, const std::string& error) {
    std::lock_guard<std::mutex> lock(mu_);
    queues_[i].finished = true;
    queues_[i].error = error;
    ready_.notify_all();
  }

  // Pops the earliest event that can no longer be preceded by another source's event: kEvent;
  // kDone when every source has finished and every queue is empty; kIdle when nothing could be
  // popped within timeout_s (so the caller can look at its stop flag: an idle UDP source or a
  // long stamp gap in a replay must not make slam_live deaf to SIGINT).
  enum class PopResult { kEvent, kIdle, kDone };
  PopResult Pop(SourceEvent* out, double reorder_wait_s, double timeout_s) {
    std::unique_lock<std::mutex> lock(mu_);
    const double deadline = SteadyNowS() + timeout_s;
    while (true) {
      int best = -1;
      bool all_done = true;
      for (size_t i = 0; i < queues_.size(); ++i) {
        const SourceQueue& q = queues_[i];
        if (!q.events.empty() &&
            (best < 0 || q.events.front().stamp < queues_[best].events.front().stamp)) {
          best = static_cast<int>(i);
        }
        if (!q.finished || !q.events.empty()) all_done = false;
      }
      if (all_done) return PopResult::kDone;
      if (best >= 0) {
        const SourceEvent& head = queues_[best].events.front();
        bool ready = true;
        for (size_t i = 0; i < queues_.size(); ++i) {
          if (static_cast<int>(i) == best || queues_[i].finished || !queues_[i].events.empty()) {
            continue;
          }
          if (SteadyNowS() - head.arrival_wall_s < reorder_wait_s) ready = false;
        }
        if (ready) {
          SourceQueue& q = queues_[best];
          *out = std::move(q.events.front());
          q.events.pop_front();
          if (out->type == EventType::kDepth) --q.depth;
          if (out->type == EventType::kColor) --q.color;
          space_.notify_all();
          return PopResult::kEvent;
        }
      }
      if (SteadyNowS() >= deadline) return PopResult::kIdle;
      ready_.wait_for(lock, std::chrono::milliseconds(5));
    }
  }

  void Close() {
    std::lock_guard<std::mutex> lock(mu_);
    closing_ = true;
    space_.notify_all();
  }
  size_t dropped_depth() const {
    std::lock_guard<std::mutex> lock(mu_);
    return dropped_depth_;
  }
  size_t dropped_color() const {
    std::lock_guard<std::mutex> lock(mu_);
    return dropped_color_;
  }
  size_t Depth() const {
    std::lock_guard<std::mutex> lock(mu_);
    size_t n = 0;
    for (const SourceQueue& q : queues_) n += q.events.size();
    return n;
  }
  std::string Errors() const {
    std::lock_guard<std::mutex> lock(mu_);
    std::string e;
    for (const SourceQueue& q : queues_) {
      if (!q.error.empty()) e += (e.empty() ? "" : "; ") + q.error;
    }
    return e;
  }

 private:
  static constexpr size_t kMaxEncoderBacklog = 20000;
  mutable std::mutex mu_;
  std::condition_variable ready_, space_;
  std::vector<SourceQueue> queues_;
  size_t depth_cap_, color_cap_;
  size_t dropped_depth_ = 0, dropped_color_ = 0;
  bool closing_ = false;
};

// The mapping thread: inserts finalized keyframe clouds, writes snapshots. Its queue is bounded:
// when full the pipeline waits (so it falls behind and drops depth frames at its input instead
// of losing map content or growing memory).
class MappingThread {
 public:
  MappingThread(const map::VoxelMapConfig& config, size_t capacity, double snapshot_every_s,
                std::string out_dir, std::string title, view::ViewHub* view)
      : map_(config),
        capacity_(capacity),
        snapshot_every_s_(snapshot_every_s),
        out_dir_(std::move(out_dir)),
        title_(std::move(title)),
        view_(view),
        thread_([this] { Loop(); }) {}
  ~MappingThread() { Join(); }

  void Push(PointCloud cloud, const Eigen::Isometry3d& T_world_cam) {
    std::unique_lock<std::mutex> lock(mu_);
    space_.wait(lock, [&] { return queue_.size() < capacity_; });
    queue_.push_back({std::move(cloud), T_world_cam});
    max_depth_ = std::max(max_depth_, queue_.size());
    ready_.notify_all();
  }
  void Join() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      done_ = true;
      ready_.notify_all();
    }
    if (thread_.joinable()) thread_.join();
  }
  const map::ColorVoxelMap& map() const { return map_; }
  size_t QueueDepth() {
    std::lock_guard<std::mutex> lock(mu_);
    return queue_.size();
  }
  size_t max_depth() const { return max_depth_; }
  size_t insertions() const { return insertions_; }
  size_t snapshots() const { return snapshots_; }
  const std::string& error() const { return error_; }

 private:
  struct Item {
    PointCloud cloud;
    Eigen::Isometry3d T_world_cam;
  };
  void Loop() {
    if (view_) {
      map_.SetChangeTracking(true);
      view_->PublishMapRebuilt({}, map_.config().resolution_m);
    }
    auto last_snapshot = std::chrono::steady_clock::now();
    while (true) {
      Item item;
      {
        std::unique_lock<std::mutex> lock(mu_);
        ready_.wait(lock, [&] { return !queue_.empty() || done_; });
        if (queue_.empty() && done_) return;
        item = std::move(queue_.front());
        queue_.pop_front();
        space_.notify_all();
      }
      map_.Insert(item.cloud, item.T_world_cam);
      if (view_) view_->PublishMapChanges(map_.TakeChanges());
      ++insertions_;
      positions_.push_back(item.T_world_cam.translation());
      if (snapshot_every_s_ > 0 && std::chrono::steady_clock::now() - last_snapshot >
                                       std::chrono::duration<double>(snapshot_every_s_)) {
        last_snapshot = std::chrono::steady_clock::now();
        try {
          map::TrajectoryOverlay o;
          o.name = "camera";
          o.rgb = {230, 30, 30};
          o.positions_m = positions_;
          WriteMapSnapshot(out_dir_, map_, {o}, title_);
          ++snapshots_;
        } catch (const std::exception& e) {
          error_ = e.what();
        }
      }
    }
  }

  map::ColorVoxelMap map_;
  size_t capacity_;
  double snapshot_every_s_;
  std::string out_dir_, title_;
  view::ViewHub* view_;
  std::mutex mu_;
  std::condition_variable ready_, space_;
  std::deque<Item> queue_;
  bool done_ = false;
  size_t max_depth_ = 0, insertions_ = 0, snapshots_ = 0;
  std::vector<Eigen::Vector3d> positions_;
  std::string error_;
  std::thread thread_;
};

class PoseUdp {
 public:
  explicit PoseUdp(const std::string& host_port) {
    const size_t colon = host_port.rfind(':');
    if (colon == std::string::npos) throw std::invalid_argument("--pose-udp expects HOST:PORT");
    addrinfo hints{};
    hints.ai_family = AF_INET;
    hints.ai_socktype = SOCK_DGRAM;
    addrinfo* res = nullptr;
    if (getaddrinfo(host_port.substr(0, colon).c_str(), host_port.substr(colon + 1).c_str(), &hints,
                    &res) != 0 ||
        !res) {
      throw std::invalid_argument("--pose-udp: cannot resolve " + host_port);
    }
    std::memcpy(&addr_, res->ai_addr, sizeof(sockaddr_in));
    freeaddrinfo(res);
    fd_ = ::socket(AF_INET, SOCK_DGRAM, 0);
    if (fd_ < 0) throw std::runtime_error("--pose-udp: cannot create a socket");
  }
  ~PoseUdp() {
    if (fd_ >= 0) ::close(fd_);
  }
  void Send(const std::string& line) {
    ::sendto(fd_, line.data(), line.size(), 0, reinterpret_cast<const sockaddr*>(&addr_),
             sizeof(addr_));
  }

 private:
  int fd_ = -1;
  sockaddr_in addr_{};
};

// Rejected lines (malformed, non-increasing, implausible stamp jumps) of every line-protocol
// source.
size_t EncoderLineRejections(const std::vector<std::unique_ptr<Source>>& sources) {
  size_t n = 0;
  for (const auto& s : sources) {
    if (const std::optional<EncoderStreamStats> st = s->LineStats()) n += st->rejected();
  }
  return n;
}

// Per-source line counters for live_stats.json and report.json.
json EncoderStreamReport(const std::vector<std::unique_ptr<Source>>& sources) {
  json out = json::object();
  for (const auto& s : sources) {
    const std::optional<EncoderStreamStats> st = s->LineStats();
    if (!st) continue;
    out[s->Name()] = {{"lines", st->lines},
                      {"samples", st->samples},
                      {"rejected", st->rejected()},
                      {"parse_errors", st->parse_errors},
                      {"non_monotonic", st->non_monotonic},
                      {"stamp_jumps", st->stamp_jumps},
                      {"resyncs", st->resyncs},
                      {"last_error", st->last_error}};
  }
  return out;
}

}  // namespace

int RunLive(LiveOptions options, std::atomic<bool>* stop) {
  const double wall_start = SteadyNowS();
  EnsureDirectory(options.out_dir);
  PipelineConfig config;
  if (!options.config_path.empty()) LoadPipelineConfig(options.config_path, &config);
  for (const std::string& kv : options.overrides) ApplyPipelineOverride(kv, &config);
  if (!options.mode.empty()) config.mode = options.mode;
  const std::vector<StampedPose>& gt = options.groundtruth;
  if (config.initial_pose_from_groundtruth && !gt.empty() && !config.estimator.has_initial_pose) {
    config.estimator.has_initial_pose = true;
    const Eigen::Isometry3d T_gt_base =
        options.run_config.groundtruth_frame == GroundTruthFrame::kCamera
            ? options.run_config.T_base_cam.inverse()
            : Eigen::Isometry3d::Identity();
    config.estimator.T_world_base_initial = gt.front().pose * T_gt_base;
  }
  SlamPipeline pipeline(options.run_config, options.landmarks, config);
  std::unique_ptr<MappingThread> mapping;
  // Snapshots replace map files during the run: the earlier set is no longer complete.
  if (config.build_map && options.snapshot_every_s > 0) InvalidateOutputSet(options.out_dir);
  if (config.build_map) {
    mapping = std::make_unique<MappingThread>(config.map, options.map_queue_capacity,
                                              options.snapshot_every_s, options.out_dir,
                                              options.run_name + " (live)", options.view);
    pipeline.SetMapSink([&mapping](int64_t, PointCloud cloud, const Eigen::Isometry3d& T) {
      mapping->Push(std::move(cloud), T);
    });
  }

  std::unique_ptr<RunWriter> recorder;
  std::mutex record_mu;
  if (!options.record_dir.empty()) {
    recorder =
        std::make_unique<RunWriter>(options.record_dir, options.run_config, /*streaming=*/true);
    if (options.landmarks) recorder->SetLandmarks(*options.landmarks);
  }

  std::unique_ptr<PoseUdp> udp;
  if (!options.pose_udp.empty()) udp = std::make_unique<PoseUdp>(options.pose_udp);

  // Latency bookkeeping: arrival time of each depth frame, by stamp.
  std::optional<ViewFeed> view;
  if (options.view) view.emplace(options.view, options.run_config, options.landmarks);
  std::map<double, double> arrival_by_stamp;
  std::vector<double> latencies_ms;
  double first_stamp = NAN, last_stamp = NAN;
  pipeline.on_pose = [&](double stamp, const Eigen::Isometry3d& T) {
    auto it = arrival_by_stamp.find(stamp);
    if (it != arrival_by_stamp.end()) {
      latencies_ms.push_back((SteadyNowS() - it->second) * 1e3);
      arrival_by_stamp.erase(arrival_by_stamp.begin(), std::next(it));
    }
    if (view) view->OnPose(stamp, T);
    if (options.poses_to_stdout || udp) {
      const std::string line = FormatTumLine(stamp, T) + "\n";
      if (options.poses_to_stdout) {
        std::fputs(line.c_str(), stdout);
        std::fflush(stdout);
      }
      if (udp) udp->Send(line);
    }
  };

  InputQueues queues(options.sources.size(), options.depth_queue_capacity,
                     options.color_queue_capacity);
  std::vector<std::thread> acquisition;
  for (size_t i = 0; i < options.sources.size(); ++i) {
    acquisition.emplace_back([&, i] {
      Source& src = *options.sources[i];
      std::string error;
      try {
        SourceEvent e;
        while (src.Next(&e)) {
          if (recorder) {
            std::lock_guard<std::mutex> lock(record_mu);
            switch (e.type) {
              case EventType::kEncoder:
                recorder->AddEncoder(e.encoder);
                break;
              case EventType::kOdometryPose:
                recorder->AddOdometryPose(e.odometry_pose);
                break;
              case EventType::kDepth:
                recorder->AddDepth(e.depth);
                break;
              case EventType::kColor:
                recorder->AddColor(e.color, true);
                break;
            }
          }
          queues.Push(i, std::move(e));
          e = SourceEvent{};
        }
      } catch (const std::exception& ex) {
        error = src.Name() + ": " + ex.what();
        if (stop) stop->store(true);
      }
      queues.Finish(i, error);
    });
  }

  std::vector<double> frame_ms;
  size_t depth_in = 0;
  double last_status = SteadyNowS();
  size_t depth_at_last_status = 0;
  bool stopping = false;
  EncoderTickUnwrapper ticks(options.run_config.wheels);  // wrap-around, impossible jumps
  // Status on stderr every second, also while no event arrives.
  auto PrintStatus = [&](bool force) {
    const double now = SteadyNowS();
    if ((!options.status_line && !view) || (!force && now - last_status < 1.0)) return;
    const double rate = (depth_in - depth_at_last_status) / std::max(1e-9, now - last_status);
    const double lat = latencies_ms.empty() ? 0.0 : latencies_ms.back();
    if (view) view->Status(pipeline, rate, lat, static_cast<int64_t>(queues.dropped_depth()));
    if (options.status_line)
      std::fprintf(stderr,
                   "\rslam_live: %.1f Hz depth in, latency %.1f ms, dropped %zu depth / %zu rgb, "
                   "rejected %zu encoder lines, queues: input %zu map %zu   ",
                   rate, lat, queues.dropped_depth(), queues.dropped_color(),
                   EncoderLineRejections(options.sources) + ticks.stats().tick_jumps,
                   queues.Depth(), mapping ? mapping->QueueDepth() : 0);
    last_status = now;
    depth_at_last_status = depth_in;
  };
  SourceEvent e;
  while (true) {
    if (!stopping && stop && stop->load()) {
      stopping = true;
      for (auto& s : options.sources) s->Stop();
    }
    // Wakes up at least every 50 ms to look at the stop flag (set by the signal handler).
    const InputQueues::PopResult popped = queues.Pop(&e, options.reorder_wait_s, 0.05);
    if (popped == InputQueues::PopResult::kDone) break;
    if (popped == InputQueues::PopResult::kIdle) {
      PrintStatus(false);
      continue;
    }
    if (std::isnan(first_stamp)) first_stamp = e.stamp;
    last_stamp = std::isnan(last_stamp) ? e.stamp : std::max(last_stamp, e.stamp);
    switch (e.type) {
      case EventType::kEncoder: {
        EncoderSample unwrapped;
        if (ticks.Accept(e.encoder, &unwrapped)) pipeline.OnEncoder(unwrapped);
        break;
      }
      case EventType::kOdometryPose:
        pipeline.OnOdometryPose(e.odometry_pose);
        break;
      case EventType::kDepth: {
        ++depth_in;
        arrival_by_stamp[e.depth.stamp] = e.arrival_wall_s;
        ScopedStage s(nullptr, "");
        pipeline.OnDepth(std::move(e.depth));
        frame_ms.push_back(s.ElapsedMs());
        if (view) view->AfterDepth(pipeline);
        break;
      }
      case EventType::kColor:
        if (options.view) options.view->PublishImage(e.color.stamp, e.color.image);
        pipeline.OnColor(std::move(e.color));
        break;
    }
    PrintStatus(false);
    e = SourceEvent{};
  }
  queues.Close();
  for (std::thread& t : acquisition) t.join();
  PrintStatus(true);
  if (options.status_line) std::fprintf(stderr, "\n");
  const std::string source_errors = queues.Errors();

  pipeline.Finish();
  if (mapping) mapping->Join();
  if (view) {
    view->AfterDepth(pipeline);
    options.view->PublishEnd();
  }
  if (recorder) {
    for (const StampedPose& p : gt) recorder->AddGroundTruth(p.stamp, p.pose);
    recorder->Close();
  }

  ReportInputs in;
  in.run = options.run_name;
  in.duration_s = std::isnan(first_stamp) ? 0.0 : last_stamp - first_stamp;
  in.wall_s = SteadyNowS() - wall_start;
  in.frame_ms = frame_ms;
  in.groundtruth = &gt;
  const map::ColorVoxelMap* map = mapping ? &mapping->map() : nullptr;
  json report = BuildReport(pipeline, map, in);
  const json encoder_streams = EncoderStreamReport(options.sources);
  report["encoder_streams"] = encoder_streams;
  report["encoder_line_rejections"] = EncoderLineRejections(options.sources);
  const json tick_report = {{"accepted", ticks.stats().accepted},
                            {"wraps", ticks.stats().wraps},
                            {"rejected_jumps", ticks.stats().tick_jumps},
                            {"resyncs", ticks.stats().resyncs}};
  report["encoder_ticks"] = tick_report;

  json stats;
  stats["depth_frames_received"] = depth_in + queues.dropped_depth();
  stats["depth_frames_processed"] = depth_in;
  stats["dropped_frames"] = queues.dropped_depth();
  stats["dropped_color_images"] = queues.dropped_color();
  stats["latency_median_ms"] = StageTimes::Percentile(latencies_ms, 0.5);
  stats["latency_p95_ms"] = StageTimes::Percentile(latencies_ms, 0.95);
  stats["latency_max_ms"] = StageTimes::Percentile(latencies_ms, 1.0);
  stats["poses_output"] = latencies_ms.size();
  stats["peak_rss_mb"] = PeakRssMb();
  stats["map_insertions"] = mapping ? mapping->insertions() : 0;
  stats["map_queue_max"] = mapping ? mapping->max_depth() : 0;
  stats["map_snapshots"] = mapping ? mapping->snapshots() : 0;
  stats["wall_s"] = in.wall_s;
  stats["sensor_duration_s"] = in.duration_s;
  stats["interrupted"] = stopping;
  stats["source_errors"] = source_errors;
  stats["encoder_streams"] = encoder_streams;
  stats["encoder_line_rejections"] = EncoderLineRejections(options.sources);
  stats["encoder_ticks"] = tick_report;
  // One set with the other outputs (an interrupted live run still writes a complete set: the
  // stop flag ends acquisition, not the writing).
  OutputOptions oo;
  oo.extra_json["live_stats.json"] = stats;
  WriteSlamOutputs(options.out_dir, pipeline, map, gt, report, oo);
  if (!source_errors.empty()) {
    std::fprintf(stderr, "slam_live: %s\n", source_errors.c_str());
    return 1;
  }
  return 0;
}

}  // namespace tofslam::pipeline
