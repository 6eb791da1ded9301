// The one interface behind which every event producer sits (DESIGN.md "Data flow", step 1): log
// replay, the simulator and live devices all yield time-ordered SourceEvents. A runner owns one
// acquisition thread per Source, calls Next() in a loop and Stop()s the sources on shutdown.
//
// Clocks: `stamp` is the sensor stamp in seconds. Replay keeps the run's stamps; live device
// sources stamp on the steady clock (SteadyNowS(), CLOCK_MONOTONIC: seconds since boot on Linux)
// unless configured otherwise, so that streams from different devices share one time base.
// `arrival_wall_s` is always steady-clock seconds: the moment the event became available to the
// program, so latency = (time the pose is output) - arrival_wall_s, or - stamp for live devices.
#pragma once

#include <deque>
#include <optional>
#include <string>
#include <utility>

#include "sensors/io/run_reader.h"
#include "sensors/live/encoder_line_protocol.h"
#include "sensors/measurements.h"

namespace tofslam {

struct SourceEvent {
  EventType type = EventType::kEncoder;
  double stamp = 0.0;           // sensor stamp, seconds
  double arrival_wall_s = 0.0;  // steady-clock seconds when the event became available
  // Exactly the member matching `type` is filled (its own stamp equals `stamp`).
  EncoderSample encoder;
  OdometryPoseSample odometry_pose;
  DepthFrame depth;
  ColorImage color;
};

class Source {
 public:
  virtual ~Source() = default;
  virtual std::string Name() const = 0;
  // Blocks until the next event (true), the end of the stream (false) or Stop() (false).
  virtual bool Next(SourceEvent* event) = 0;
  // Thread-safe; makes a blocked Next() return false promptly (<= 100 ms), and every later call
  // too.
  virtual void Stop() = 0;
  // Which streams this source delivers (so a runner knows what to wait for).
  virtual bool ProvidesEncoders() const = 0;
  virtual bool ProvidesDepth() const = 0;
  virtual bool ProvidesColor() const = 0;
  // Thread-safe counters of a line-protocol stream (UDP / serial encoders: accepted and rejected
  // lines, for the status line and the reports); nullopt for sources that decode no lines.
  virtual std::optional<EncoderStreamStats> LineStats() const { return std::nullopt; }
};

// Steady (monotonic) clock in seconds: the clock of arrival_wall_s and of live device stamps.
double SteadyNowS();

// Moves the oldest of the decoded (sample, arrival) pairs of an encoder stream into *event;
// false when there is none.
bool PopEncoderEvent(std::deque<std::pair<EncoderSample, double>>* pending, SourceEvent* event);

}  // namespace tofslam
