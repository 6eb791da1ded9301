// The wheel-encoder line protocol spoken by the UDP and serial encoder sources.
//
// Protocol (ASCII, one reading per line; the same columns as a run's odometry.txt):
//
//     stamp left_ticks right_ticks [steering_rad]
//
//   stamp          seconds, decimal (e.g. 1718.250031); the sensor's clock
//   left_ticks     cumulative tick count of the left (rear) wheel, signed 64-bit integer
//   right_ticks    cumulative tick count of the right (rear) wheel, signed 64-bit integer
//   steering_rad   optional, steering angle in radians (positive = turning left), Ackermann robots
//
// - Fields are separated by spaces or tabs. A line ends with "\n", "\r\n" or "\r"; empty lines are
//   ignored; '#' starts a comment that runs to the end of the line.
// - Over UDP a datagram carries one or more lines; the end of the datagram also ends a line.
//   Over a serial port lines may be split across reads at any byte.
// - Stamps must increase strictly; a reading whose stamp does not increase is rejected and
//   counted (a reordered datagram, a rebooted microcontroller), as is any malformed line. Bad lines
//   never stop the stream: they are counted and the last error is kept for the status line.
// - A stamp that runs ahead of the last accepted one by more than the receive clock elapsed in
//   between plus max_stamp_jump_s is implausible (a corrupted stamp, `1000010 10000 10000`): it is
//   rejected and counted, so one bad stamp cannot make every later reading "non-increasing".
//   When resync_after_lines consecutive rejected readings agree with each other (increasing, and
//   advancing like the receive clock), the sender's clock has really changed (a reboot, a clock
//   step): the decoder resyncs, mapping the new stamps so that they continue the old time line
//   by the receive clock (downstream stamps stay increasing), and counts the resync.
// - Lines longer than max_line_bytes (256) are rejected, so garbage on the wire cannot grow memory.
// - Time base: the stamp used downstream is stamp + time_offset_s. The live depth and colour
//   sources stamp on the steady clock (sensors/live/source.h), so a microcontroller with its own
//   clock either sets time_offset_s to the difference of the clocks, sets align_to_arrival (the
//   offset is taken from the first accepted reading: arrival - stamp, plus time_offset_s), or sets
//   use_arrival_time (stamp = receive time on the steady clock + time_offset_s; readings received
//   in one read are spaced 1 µs apart so they stay strictly increasing).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "sensors/io/encoder_fields.h"
#include "sensors/measurements.h"

namespace tofslam {

struct EncoderProtocolOptions {
  double time_offset_s = 0.0;     // added to every stamp (sensor or arrival)
  bool use_arrival_time = false;  // stamp with the receive clock instead of the sensor's
  bool align_to_arrival = false;  // offset = arrival - stamp of the first reading (+ time_offset_s)
  size_t max_line_bytes = 256;    // longer lines are rejected
  double max_stamp_jump_s = 1.0;  // allowed lead of a stamp over the receive clock's elapsed time
  int resync_after_lines = 5;     // consistent rejected readings that establish a new clock
  // Empty when valid, otherwise what is wrong.
  std::string Validate() const;
};

enum class EncoderLineStatus {
  kSample,  // `sample` holds a reading
  kEmpty,   // blank line or comment: nothing to do
  kError,   // `error` says which field is wrong
};

struct EncoderLineResult {
  EncoderLineStatus status = EncoderLineStatus::kEmpty;
  EncoderSample sample;  // stamp already includes options.time_offset_s (or the arrival time)
  std::string error;     // e.g. "field right_ticks: 'x' is not an integer"
  bool ok() const { return status == EncoderLineStatus::kSample; }
};

// Parses one line (a trailing "\r\n" is tolerated). Stateless and never throws: the monotonic
// check and align_to_arrival need a stream, see EncoderStreamDecoder.
EncoderLineResult ParseEncoderLine(std::string_view line, const EncoderProtocolOptions& options,
                                   double arrival_wall_s = 0.0);

struct EncoderStreamStats {
  size_t lines = 0;          // non-empty lines seen
  size_t samples = 0;        // accepted readings
  size_t parse_errors = 0;   // malformed lines (including over-long ones)
  size_t non_monotonic = 0;  // readings rejected because their stamp did not increase
  size_t stamp_jumps = 0;    // readings rejected because their stamp jumped implausibly ahead
  size_t resyncs = 0;        // times the decoder adopted a new sender clock
  std::string last_error;    // the most recent rejection, for a status line
  size_t rejected() const { return parse_errors + non_monotonic + stamp_jumps; }
};

// One encoder stream: splits bytes into lines, parses them, enforces increasing stamps.
class EncoderStreamDecoder {
 public:
  explicit EncoderStreamDecoder(const EncoderProtocolOptions& options = {});

  // Feeds raw bytes received at arrival_wall_s; accepted readings are appended to `out`. A line
  // left incomplete at the end is kept for the next call.
  void Feed(std::string_view bytes, double arrival_wall_s, std::vector<EncoderSample>* out);
  // Ends a message (a UDP datagram): an incomplete final line is parsed as a complete one.
  void EndMessage(double arrival_wall_s, std::vector<EncoderSample>* out);
  // Parses one complete line and applies the stream checks.
  EncoderLineResult Accept(std::string_view line, double arrival_wall_s);

  const EncoderStreamStats& stats() const { return stats_; }
  const EncoderProtocolOptions& options() const { return options_; }

 private:
  void Reject(EncoderLineResult* result, const std::string& why, size_t* counter);
  // Stamp checks of a parsed reading (monotonic, plausible jump, resync); false when rejected.
  bool CheckStamp(EncoderLineResult* r, double arrival_wall_s);
  // The alignment to the arrival clock (first reading) and the offset of the last resync.
  void ApplyClockOffsets(double* stamp, double arrival_wall_s);
  // A reading behind or implausibly ahead of the previous one: rejected, or, after enough of
  // them agree, the time line continues by the receive clock (false: rejected).
  bool Resync(EncoderLineResult* r, bool behind, double elapsed, double arrival_wall_s);
  // Whether a rejected reading continues the run of consistent rejected ones (resync candidates).
  bool ContinuesCandidates(double stamp, double arrival_wall_s) const;

  EncoderProtocolOptions options_;
  EncoderStreamStats stats_;
  std::string partial_;      // bytes of the current, unterminated line
  bool discarding_ = false;  // inside an over-long line: skip to its end
  bool have_last_ = false;
  double last_stamp_ = 0.0;
  double last_arrival_s_ = 0.0;   // receive time of the last accepted reading
  double resync_offset_s_ = 0.0;  // added after a resync so the time line continues
  int candidates_ = 0;            // consecutive consistent rejected readings
  double candidate_stamp_ = 0.0, candidate_arrival_s_ = 0.0;  // the latest of them
  bool have_alignment_ = false;
  double alignment_s_ = 0.0;  // align_to_arrival offset
};

}  // namespace tofslam
