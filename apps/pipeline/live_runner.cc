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

#include "apps/pipeline/initial_pose.h"
#include "apps/pipeline/mapping_thread.h"
#include "apps/pipeline/output_set.h"
#include "apps/pipeline/slam_outputs.h"
#include "apps/pipeline/slam_pipeline.h"
#include "apps/pipeline/view_feed.h"
#include "map/color_voxel_map.h"
#include "map/map_render.h"
#include "sensors/atomic_file.h"
#include "sensors/encoder_ticks.h"
#include "sensors/input_error.h"
#include "sensors/io/run_writer.h"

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

// The --config file, --set overrides and --mode; the initial pose from the ground truth when
// the replay has one (at its first depth frame, as slam_offline does).
PipelineConfig LiveConfig(const LiveOptions& options) {
  PipelineConfig config;
  config.loop_closure.solve_in_background = true;  // live: the front end never waits for it
  if (!options.config_path.empty()) LoadPipelineConfig(options.config_path, &config);
  for (const std::string& kv : options.overrides) ApplyPipelineOverride(kv, &config);
  if (!options.mode.empty()) config.mode = backend::ParseEstimatorMode(options.mode);
  const std::vector<StampedPose>& gt = options.groundtruth;
  if (config.initial_pose_from_groundtruth && !gt.empty() && !config.estimator.has_initial_pose) {
    if (const auto T0 = InitialPoseFromGroundTruth(
            gt, options.run_config, options.first_depth_stamp.value_or(gt.front().stamp))) {
      config.estimator.has_initial_pose = true;
      config.estimator.T_world_base_initial = *T0;
    }
  }
  return config;
}

// One live run: acquisition threads feed the input queues, this thread runs the pipeline on the
// events in stamp order, the mapping thread inserts keyframe clouds; at the end one output set.
class LiveSession {
 public:
  LiveSession(LiveOptions& options, std::atomic<bool>* stop)
      : options_(options),
        stop_(stop),
        pipeline_(options.run_config, options.landmarks, LiveConfig(options)),
        queues_(options.sources.size(), options.depth_queue_capacity, options.color_queue_capacity),
        ticks_(options.run_config.wheels) {
    StartMapping();
    if (!options.record_dir.empty()) {
      recorder_ = std::make_unique<RunWriter>(options.record_dir, options.run_config,
                                              /*streaming=*/true);
      if (options.landmarks) recorder_->SetLandmarks(*options.landmarks);
    }
    if (!options.pose_udp.empty()) udp_ = std::make_unique<PoseUdp>(options.pose_udp);
    if (options.view) view_.emplace(options.view, options.run_config, options.landmarks);
    pipeline_.on_pose = [this](double stamp, const Eigen::Isometry3d& T) { OnPose(stamp, T); };
  }

  // After an exception (Finish() not reached): the sources stop and their threads are joined.
  ~LiveSession() {
    for (auto& s : options_.sources) s->Stop();
    queues_.Close();
    for (std::thread& t : acquisition_)
      if (t.joinable()) t.join();
  }
  LiveSession(const LiveSession&) = delete;
  LiveSession& operator=(const LiveSession&) = delete;

  void StartAcquisition() {
    for (size_t i = 0; i < options_.sources.size(); ++i) {
      acquisition_.emplace_back([this, i] { Acquire(i); });
    }
  }

  // Until every source is done; SIGINT (the stop flag) stops the sources, the queues drain.
  void EventLoop() {
    SourceEvent e;
    while (true) {
      if (!stopping_ && stop_ && stop_->load()) {
        stopping_ = true;
        for (auto& s : options_.sources) s->Stop();
      }
      // Wakes up at least every 50 ms to look at the stop flag (set by the signal handler).
      const InputQueues::PopResult popped = queues_.Pop(&e, options_.reorder_wait_s, 0.05);
      if (popped == InputQueues::PopResult::kDone) break;
      if (popped == InputQueues::PopResult::kEvent) Dispatch(&e);
      PrintStatus(false);
      e = SourceEvent{};
    }
  }

  // Joins the threads and finishes the pipeline, the map and the recording.
  void Finish() {
    queues_.Close();
    for (std::thread& t : acquisition_) t.join();
    PrintStatus(true);
    if (options_.status_line) std::fprintf(stderr, "\n");
    source_errors_ = queues_.Errors();
    pipeline_.Finish();
    if (mapping_) mapping_->Join();
    if (view_) {
      view_->AfterDepth(pipeline_);
      options_.view->PublishEnd();
    }
    if (recorder_) {
      for (const StampedPose& p : options_.groundtruth) recorder_->AddGroundTruth(p.stamp, p.pose);
      recorder_->Close();
    }
  }

  // report.json (with the encoder streams' counters) and live_stats.json in one output set.
  // Returns the exit code (1 when a source failed).
  int WriteOutputs(double wall_start) {
    ReportInputs in;
    in.run = options_.run_name;
    in.duration_s = std::isnan(first_stamp_) ? 0.0 : last_stamp_ - first_stamp_;
    in.wall_s = SteadyNowS() - wall_start;
    in.frame_ms = frame_ms_;
    in.groundtruth = &options_.groundtruth;
    const map::ColorVoxelMap* map = mapping_ ? &mapping_->map() : nullptr;
    json report = BuildReport(pipeline_, map, in);
    const json inputs = InputCounters();
    for (const auto& [key, value] : inputs.items()) report[key] = value;
    // One set with the other outputs (an interrupted live run still writes a complete set: the
    // stop flag ends acquisition, not the writing).
    OutputOptions oo;
    const json stats = LiveStats(in, inputs);
    oo.extra_json["live_stats.json"] = stats;
    WriteSlamOutputs(options_.out_dir, pipeline_, map, options_.groundtruth, report, oo);
    std::fprintf(stderr,
                 "slam_live: %zu depth frames in %.1f s, latency median %.1f ms (p95 %.1f), CPU "
                 "%.0f %% of one core\n",
                 depth_in_, in.wall_s, stats["latency_median_ms"].get<double>(),
                 stats["latency_p95_ms"].get<double>(),
                 stats["cpu_percent_of_one_core"].get<double>());
    if (source_errors_.empty()) return 0;
    std::fprintf(stderr, "slam_live: %s\n", source_errors_.c_str());
    return 1;
  }

 private:
  void StartMapping() {
    const PipelineConfig& config = pipeline_.config();
    if (!config.build_map) return;
    // Snapshots replace map files during the run: the earlier set is no longer complete.
    if (options_.snapshot_every_s > 0) InvalidateOutputSet(options_.out_dir);
    MappingThreadOptions mo;
    mo.map = config.map;
    mo.capacity = options_.map_queue_capacity;
    mo.snapshot_every_s = options_.snapshot_every_s;
    mo.out_dir = options_.out_dir;
    mo.title = options_.run_name + " (live)";
    mo.view = options_.view;
    mo.rays = pipeline_.MapCloudRays();
    mo.keep_clouds = pipeline_.loop_closing() != nullptr;
    mapping_ = std::make_unique<MappingThread>(std::move(mo));
    pipeline_.SetMapSink([this](int64_t id, PointCloud cloud, const Eigen::Isometry3d& T) {
      mapping_->Push(id, std::move(cloud), T);
    });
    pipeline_.SetMapPosesSink(
        [this](std::map<int64_t, Eigen::Isometry3d> T) { mapping_->Rebuild(std::move(T)); });
  }

  // Acquisition thread of source i: every event is recorded (--record), then queued.
  void Acquire(size_t i) {
    Source& src = *options_.sources[i];
    std::string error;
    try {
      SourceEvent e;
      while (src.Next(&e)) {
        if (recorder_) Record(e);
        queues_.Push(i, std::move(e));
        e = SourceEvent{};
      }
    } catch (const std::exception& ex) {
      error = src.Name() + ": " + ex.what();
      if (stop_) stop_->store(true);
    }
    queues_.Finish(i, error);
  }

  void Record(const SourceEvent& e) {
    std::lock_guard<std::mutex> lock(record_mu_);
    switch (e.type) {
      case EventType::kEncoder:
        recorder_->AddEncoder(e.encoder);
        break;
      case EventType::kOdometryPose:
        recorder_->AddOdometryPose(e.odometry_pose);
        break;
      case EventType::kDepth:
        recorder_->AddDepth(e.depth);
        break;
      case EventType::kColor:
        recorder_->AddColor(e.color, true);
        break;
    }
  }

  void Dispatch(SourceEvent* e) {
    if (std::isnan(first_stamp_)) first_stamp_ = e->stamp;
    last_stamp_ = std::isnan(last_stamp_) ? e->stamp : std::max(last_stamp_, e->stamp);
    switch (e->type) {
      case EventType::kEncoder: {
        EncoderSample unwrapped;  // wrap-around and impossible jumps (sensors/encoder_ticks.h)
        if (ticks_.Accept(e->encoder, &unwrapped)) pipeline_.OnEncoder(unwrapped);
        break;
      }
      case EventType::kOdometryPose:
        pipeline_.OnOdometryPose(e->odometry_pose);
        break;
      case EventType::kDepth: {
        ++depth_in_;
        arrival_by_stamp_[e->depth.stamp] = e->arrival_wall_s;
        ScopedStage s(nullptr, "");
        pipeline_.OnDepth(std::move(e->depth));
        frame_ms_.push_back(s.ElapsedMs());
        if (view_) view_->AfterDepth(pipeline_);
        break;
      }
      case EventType::kColor:
        if (options_.view) options_.view->PublishImage(e->color.stamp, e->color.image);
        pipeline_.OnColor(std::move(e->color));
        break;
    }
  }

  // A new pose: latency from its depth frame's arrival, then the view, stdout and UDP.
  void OnPose(double stamp, const Eigen::Isometry3d& T) {
    auto it = arrival_by_stamp_.find(stamp);
    if (it != arrival_by_stamp_.end()) {
      latencies_ms_.push_back((SteadyNowS() - it->second) * 1e3);
      arrival_by_stamp_.erase(arrival_by_stamp_.begin(), std::next(it));
    }
    if (view_) view_->OnPose(stamp, T);
    if (!options_.poses_to_stdout && !udp_) return;
    const std::string line = FormatTumLine(stamp, T) + "\n";
    if (options_.poses_to_stdout) {
      std::fputs(line.c_str(), stdout);
      std::fflush(stdout);
    }
    if (udp_) udp_->Send(line);
  }

  // Status on stderr (and the view) every second, also while no event arrives.
  void PrintStatus(bool force) {
    const double now = SteadyNowS();
    if ((!options_.status_line && !view_) || (!force && now - last_status_ < 1.0)) return;
    const double rate = (depth_in_ - depth_at_last_status_) / std::max(1e-9, now - last_status_);
    const double lat = latencies_ms_.empty() ? 0.0 : latencies_ms_.back();
    if (view_) view_->Status(pipeline_, rate, lat, static_cast<int64_t>(queues_.dropped_depth()));
    if (options_.status_line)
      std::fprintf(stderr,
                   "\rslam_live: %.1f Hz depth in, latency %.1f ms, dropped %zu depth / %zu rgb, "
                   "rejected %zu encoder lines, queues: input %zu map %zu   ",
                   rate, lat, queues_.dropped_depth(), queues_.dropped_color(),
                   EncoderLineRejections(options_.sources) + ticks_.stats().tick_jumps,
                   queues_.Depth(), mapping_ ? mapping_->QueueDepth() : 0);
    last_status_ = now;
    depth_at_last_status_ = depth_in_;
  }

  // The encoder inputs' counters, in report.json and live_stats.json alike.
  json InputCounters() const {
    return {{"encoder_streams", EncoderStreamReport(options_.sources)},
            {"encoder_line_rejections", EncoderLineRejections(options_.sources)},
            {"encoder_ticks",
             {{"accepted", ticks_.stats().accepted},
              {"wraps", ticks_.stats().wraps},
              {"rejected_jumps", ticks_.stats().tick_jumps},
              {"resyncs", ticks_.stats().resyncs}}}};
  }

  json LiveStats(const ReportInputs& in, const json& inputs) {
    json stats;
    stats["depth_frames_received"] = depth_in_ + queues_.dropped_depth();
    stats["depth_frames_processed"] = depth_in_;
    stats["dropped_frames"] = queues_.dropped_depth();
    stats["dropped_color_images"] = queues_.dropped_color();
    stats["latency_median_ms"] = StageTimes::Percentile(latencies_ms_, 0.5);
    stats["latency_p95_ms"] = StageTimes::Percentile(latencies_ms_, 0.95);
    stats["latency_max_ms"] = StageTimes::Percentile(latencies_ms_, 1.0);
    stats["poses_output"] = latencies_ms_.size();
    stats["peak_rss_mb"] = PeakRssMb();
    stats["map_insertions"] = mapping_ ? mapping_->insertions() : 0;
    stats["map_queue_max"] = mapping_ ? mapping_->max_depth() : 0;
    stats["map_snapshots"] = mapping_ ? mapping_->snapshots() : 0;
    stats["map_rebuilds"] = mapping_ ? mapping_->rebuilds() : 0;
    // Snapshots the view sent because a client fell behind (all clients together; --serve).
    stats["view_resnapshots"] = options_.view ? options_.view->Resnapshots() : 0;
    stats["wall_s"] = in.wall_s;
    stats["sensor_duration_s"] = in.duration_s;
    const double cpu_s = CpuSeconds();
    stats["cpu_s"] = cpu_s;
    stats["cpu_percent_of_one_core"] = 100.0 * cpu_s / std::max(1e-9, in.wall_s);
    stats["interrupted"] = stopping_;
    stats["source_errors"] = source_errors_;
    for (const auto& [key, value] : inputs.items()) stats[key] = value;
    return stats;
  }

  LiveOptions& options_;
  std::atomic<bool>* stop_;
  SlamPipeline pipeline_;
  InputQueues queues_;
  EncoderTickUnwrapper ticks_;  // wrap-around, impossible jumps
  std::unique_ptr<MappingThread> mapping_;
  std::unique_ptr<RunWriter> recorder_;
  std::mutex record_mu_;
  std::unique_ptr<PoseUdp> udp_;
  std::optional<ViewFeed> view_;
  std::vector<std::thread> acquisition_;
  // Latency bookkeeping: arrival time of each depth frame, by stamp.
  std::map<double, double> arrival_by_stamp_;
  std::vector<double> latencies_ms_, frame_ms_;
  double first_stamp_ = NAN, last_stamp_ = NAN;
  size_t depth_in_ = 0, depth_at_last_status_ = 0;
  double last_status_ = SteadyNowS();
  bool stopping_ = false;
  std::string source_errors_;
};

}  // namespace

int RunLive(LiveOptions options, std::atomic<bool>* stop) {
  const double wall_start = SteadyNowS();
  EnsureDirectory(options.out_dir);
  LiveSession session(options, stop);
  session.StartAcquisition();
  session.EventLoop();
  session.Finish();
  return session.WriteOutputs(wall_start);
}

}  // namespace tofslam::pipeline
