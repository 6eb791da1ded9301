#include "sensors/live/source.h"

#include <chrono>

namespace tofslam {

double SteadyNowS() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

bool PopEncoderEvent(std::deque<std::pair<EncoderSample, double>>* pending, SourceEvent* event) {
  if (pending->empty()) return false;
  SourceEvent out;
  out.type = EventType::kEncoder;
  out.encoder = pending->front().first;
  out.stamp = out.encoder.stamp;
  out.arrival_wall_s = pending->front().second;
  pending->pop_front();
  *event = std::move(out);
  return true;
}

}  // namespace tofslam
