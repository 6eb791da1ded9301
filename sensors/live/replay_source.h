// Replays a run directory as a live source: events come out in the run's time order, released by
// the wall clock so that a runner sees them when a sensor would have delivered them.
#pragma once

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <string>

#include "sensors/io/run_reader.h"
#include "sensors/live/source.h"

namespace tofslam {

class ReplaySource : public Source {
 public:
  // Event i (stamp t_i) is released at wall time start + (t_i - t_0) / rate, where start is the
  // first call of Next() and t_0 the first event's stamp; rate = 1 is sensor time, rate <= 0 is as
  // fast as the consumer calls Next(). The run's index is copied (images are loaded lazily).
  ReplaySource(const RunReader& run, double rate);

  std::string Name() const override;
  // Loads the event's image before waiting for its release time (so loading adds no latency
  // unless it takes longer than the gap to the previous event). arrival_wall_s is the scheduled
  // release time (for rate <= 0: the time Next() returns).
  // Throws InputError ("list:line: ...") when an image in the middle of the run is invalid; the
  // bad event is consumed, so a runner that catches the error may call Next() again to go on.
  bool Next(SourceEvent* event) override;
  void Stop() override;
  bool ProvidesEncoders() const override {
    return !run_.encoders().empty() || !run_.odometry_poses().empty();
  }
  bool ProvidesDepth() const override { return !run_.depth().empty(); }
  bool ProvidesColor() const override { return !run_.rgb().empty(); }

  const RunReader& run() const { return run_; }
  double rate() const { return rate_; }
  // Number of events already returned (or skipped by an error).
  size_t position() const { return next_; }

 private:
  // Sleeps until wall time `t_s`; false when Stop() interrupted it.
  bool SleepUntil(double t_s);

  RunReader run_;
  double rate_;
  size_t next_ = 0;
  bool started_ = false;
  double start_wall_s_ = 0.0;
  std::atomic<bool> stopped_{false};
  std::mutex mutex_;
  std::condition_variable wake_;
};

}  // namespace tofslam
