#include "sensors/live/encoder_line_protocol.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "sensors/text_table.h"

namespace tofslam {

namespace {

constexpr const char* kLayout = "stamp left_ticks right_ticks [steering_rad]";

std::string FormatSeconds(double s) {
  char buf[48];
  std::snprintf(buf, sizeof(buf), "%.6f", s);
  return buf;
}

bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

// Splits on spaces/tabs, after cutting a '#' comment.
std::vector<std::string> SplitFields(std::string_view line) {
  const size_t hash = line.find('#');
  if (hash != std::string_view::npos) line = line.substr(0, hash);
  std::vector<std::string> fields;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && IsSpace(line[i])) ++i;
    const size_t begin = i;
    while (i < line.size() && !IsSpace(line[i])) ++i;
    if (i > begin) fields.emplace_back(line.substr(begin, i - begin));
  }
  return fields;
}

}  // namespace

std::string EncoderProtocolOptions::Validate() const {
  if (!std::isfinite(time_offset_s)) return "time_offset_s must be finite";
  if (use_arrival_time && align_to_arrival) {
    return "use_arrival_time and align_to_arrival exclude each other";
  }
  if (max_line_bytes < 16) return "max_line_bytes must be at least 16";
  if (!(max_stamp_jump_s > 0) || !std::isfinite(max_stamp_jump_s)) {
    return "max_stamp_jump_s must be positive and finite";
  }
  if (resync_after_lines < 1) return "resync_after_lines must be at least 1";
  return "";
}

EncoderLineResult ParseEncoderLine(std::string_view line, const EncoderProtocolOptions& options,
                                   double arrival_wall_s) {
  EncoderLineResult r;
  const std::vector<std::string> fields = SplitFields(line);
  if (fields.empty()) return r;  // kEmpty
  r.status = EncoderLineStatus::kError;
  if (fields.size() < 3 || fields.size() > 4) {
    r.error = std::string("expected '") + kLayout + "' but found " + std::to_string(fields.size()) +
              " fields";
    return r;
  }
  EncoderSample& s = r.sample;
  if (!ParseEncoderFields(fields, &s, &r.error)) return r;
  s.stamp = (options.use_arrival_time ? arrival_wall_s : s.stamp) + options.time_offset_s;
  r.status = EncoderLineStatus::kSample;
  return r;
}

EncoderStreamDecoder::EncoderStreamDecoder(const EncoderProtocolOptions& options)
    : options_(options) {}

void EncoderStreamDecoder::Reject(EncoderLineResult* result, const std::string& why,
                                  size_t* counter) {
  result->status = EncoderLineStatus::kError;
  result->error = why;
  ++*counter;
  stats_.last_error = why;
}

EncoderLineResult EncoderStreamDecoder::Accept(std::string_view line, double arrival_wall_s) {
  EncoderLineResult r = ParseEncoderLine(line, options_, arrival_wall_s);
  if (r.status == EncoderLineStatus::kEmpty) return r;
  ++stats_.lines;
  if (r.status == EncoderLineStatus::kError) {
    const std::string why = r.error;
    Reject(&r, why, &stats_.parse_errors);
    return r;
  }
  if (!CheckStamp(&r, arrival_wall_s)) return r;
  ++stats_.samples;
  return r;
}

bool EncoderStreamDecoder::ContinuesCandidates(double stamp, double arrival_wall_s) const {
  if (candidates_ == 0) return true;
  const double d_stamp = stamp - candidate_stamp_;
  const double d_arrival = arrival_wall_s - candidate_arrival_s_;
  return d_stamp > 0 && d_stamp <= std::max(0.0, d_arrival) + options_.max_stamp_jump_s;
}

void EncoderStreamDecoder::ApplyClockOffsets(double* stamp, double arrival_wall_s) {
  if (options_.align_to_arrival) {
    if (!have_alignment_) {
      // The first reading defines the clock offset: its transport delay is folded into the
      // offset, which is the best a one-way link without clock exchange can do.
      alignment_s_ = arrival_wall_s - (*stamp - options_.time_offset_s);
      have_alignment_ = true;
    }
    *stamp += alignment_s_;
  }
  *stamp += resync_offset_s_;
}

bool EncoderStreamDecoder::CheckStamp(EncoderLineResult* r, double arrival_wall_s) {
  double& stamp = r->sample.stamp;
  ApplyClockOffsets(&stamp, arrival_wall_s);
  if (!std::isfinite(stamp)) {
    Reject(r, "stamp is not finite after adding the clock offsets", &stats_.parse_errors);
    return false;
  }
  if (have_last_ && options_.use_arrival_time && stamp <= last_stamp_) {
    // Several readings in one read share the arrival time: keep them ordered and distinct.
    stamp = std::max(last_stamp_ + 1e-6, std::nextafter(last_stamp_, HUGE_VAL));
  }
  const double elapsed = std::max(0.0, arrival_wall_s - last_arrival_s_);
  const bool behind = have_last_ && stamp <= last_stamp_;
  const bool ahead = have_last_ && !options_.use_arrival_time &&
                     stamp - last_stamp_ > elapsed + options_.max_stamp_jump_s;
  if ((behind || ahead) && !Resync(r, behind, elapsed, arrival_wall_s)) return false;
  if (!std::isfinite(stamp)) {
    Reject(r, "stamp is not finite after adding the clock offsets", &stats_.parse_errors);
    return false;
  }
  candidates_ = 0;
  have_last_ = true;
  last_stamp_ = stamp;
  last_arrival_s_ = arrival_wall_s;
  return true;
}

bool EncoderStreamDecoder::Resync(EncoderLineResult* r, bool behind, double elapsed,
                                  double arrival_wall_s) {
  double& stamp = r->sample.stamp;
  candidates_ = ContinuesCandidates(stamp, arrival_wall_s) ? candidates_ + 1 : 1;
  candidate_stamp_ = stamp;
  candidate_arrival_s_ = arrival_wall_s;
  if (candidates_ < options_.resync_after_lines) {
    const std::string why = "stamp " + FormatSeconds(stamp) +
                            (behind ? " does not increase (previous "
                                    : " jumps implausibly far ahead of the previous ") +
                            FormatSeconds(last_stamp_) + (behind ? ")" : "");
    Reject(r, why, behind ? &stats_.non_monotonic : &stats_.stamp_jumps);
    return false;
  }
  // The sender's clock changed for good: continue the time line by the receive clock.
  // (nextafter: at huge stamps a small step is lost to rounding; found by fuzz_encoder_lines)
  const double mapped =
      std::max(last_stamp_ + std::max(elapsed, 1e-6), std::nextafter(last_stamp_, HUGE_VAL));
  const double offset = resync_offset_s_ + (mapped - stamp);
  if (!std::isfinite(offset) || !std::isfinite(mapped)) {
    Reject(r, "stamp cannot be mapped onto the receive clock", &stats_.parse_errors);
    return false;
  }
  resync_offset_s_ = offset;
  stamp = mapped;
  ++stats_.resyncs;
  return true;
}

void EncoderStreamDecoder::Feed(std::string_view bytes, double arrival_wall_s,
                                std::vector<EncoderSample>* out) {
  for (const char c : bytes) {
    if (c == '\n' || c == '\r') {
      if (!discarding_ && !partial_.empty()) {
        EncoderLineResult r = Accept(partial_, arrival_wall_s);
        if (r.ok()) out->push_back(r.sample);
      }
      partial_.clear();
      discarding_ = false;
      continue;
    }
    if (discarding_) continue;
    if (partial_.size() >= options_.max_line_bytes) {
      ++stats_.lines;
      ++stats_.parse_errors;
      stats_.last_error = "line longer than " + std::to_string(options_.max_line_bytes) +
                          " bytes (is the other end speaking this protocol at this baud rate?)";
      partial_.clear();
      discarding_ = true;
      continue;
    }
    partial_.push_back(c);
  }
}

void EncoderStreamDecoder::EndMessage(double arrival_wall_s, std::vector<EncoderSample>* out) {
  Feed("\n", arrival_wall_s, out);
}

}  // namespace tofslam
