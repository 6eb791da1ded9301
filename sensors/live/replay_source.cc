#include "sensors/live/replay_source.h"

#include <chrono>

namespace tofslam {

ReplaySource::ReplaySource(const RunReader& run, double rate) : run_(run), rate_(rate) {}

std::string ReplaySource::Name() const { return "replay:" + run_.dir(); }

bool ReplaySource::SleepUntil(double t_s) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point deadline{
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(t_s))};
  std::unique_lock<std::mutex> lock(mutex_);
  wake_.wait_until(lock, deadline, [this] { return stopped_.load(); });
  return !stopped_.load();
}

bool ReplaySource::Next(SourceEvent* event) {
  if (stopped_.load() || next_ >= run_.events().size()) return false;
  if (!started_) {
    started_ = true;
    start_wall_s_ = SteadyNowS();
  }
  const RunEvent& e = run_.events()[next_];
  // Consume the event before loading, so an invalid image is skipped when the caller goes on.
  ++next_;
  SourceEvent out;
  out.type = e.type;
  out.stamp = e.stamp;
  switch (e.type) {
    case EventType::kEncoder:
      out.encoder = run_.encoders()[e.index];
      break;
    case EventType::kOdometryPose:
      out.odometry_pose = run_.odometry_poses()[e.index];
      break;
    case EventType::kDepth:
      out.depth = run_.LoadDepthFrame(e.index);  // may throw InputError
      break;
    case EventType::kColor:
      out.color = run_.LoadColor(e.index);  // may throw InputError
      break;
  }
  if (rate_ > 0.0) {
    const double release_s = start_wall_s_ + (e.stamp - run_.events().front().stamp) / rate_;
    if (!SleepUntil(release_s)) return false;
    out.arrival_wall_s = release_s;
  } else {
    out.arrival_wall_s = SteadyNowS();
  }
  *event = std::move(out);
  return true;
}

void ReplaySource::Stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopped_.store(true);
  }
  wake_.notify_all();
}

}  // namespace tofslam
