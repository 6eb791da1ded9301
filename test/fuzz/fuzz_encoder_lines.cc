// The encoder line protocol (EncoderStreamDecoder) fed in chunks at arbitrary receive times,
// then the tick unwrapper: accepted stamps must increase strictly, memory stays bounded, nothing
// throws. Input: 1 byte options, then chunks of [1 byte length, 1 byte arrival step, bytes].
#include <vector>

#include "sensors/encoder_ticks.h"
#include "sensors/live/encoder_line_protocol.h"
#include "test/fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  tofslam::EncoderProtocolOptions o;
  o.align_to_arrival = data[0] & 1;
  o.use_arrival_time = !o.align_to_arrival && (data[0] & 2);
  o.resync_after_lines = 1 + (data[0] >> 4);
  tofslam::EncoderStreamDecoder d(o);
  tofslam::WheelParameters w;
  w.counter_bits = (data[0] & 4) ? 16 : 64;
  tofslam::EncoderTickUnwrapper ticks(w);
  double arrival = 1000.0, last = -1e300;
  size_t i = 1;
  std::vector<tofslam::EncoderSample> out;
  while (i + 2 <= size) {
    const size_t n = std::min<size_t>(data[i], size - i - 2);
    arrival += data[i + 1] * 0.01;
    d.Feed(std::string_view(reinterpret_cast<const char*>(data + i + 2), n), arrival, &out);
    if (data[i + 1] & 1) d.EndMessage(arrival, &out);
    i += 2 + n;
  }
  d.EndMessage(arrival, &out);
  for (const tofslam::EncoderSample& s : out) {
    if (!(s.stamp > last)) tofslam::fuzz::Finding("stamps do not increase");
    last = s.stamp;
    tofslam::EncoderSample u;
    ticks.Accept(s, &u);
  }
  if (d.stats().samples != out.size()) tofslam::fuzz::Finding("sample count mismatch");
  return 0;
}
