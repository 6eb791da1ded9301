#include "sensors/live/source_factory.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "sensors/live/replay_source.h"
#include "sensors/live/serial_encoder_source.h"
#include "sensors/live/udp_encoder_source.h"

namespace tofslam {

namespace {

bool StartsWith(const std::string& s, const std::string& prefix) {
  return s.compare(0, prefix.size(), prefix) == 0;
}

// A decimal integer in [lo, hi]; `what` names it in the error.
int ParseSpecInt(const std::string& spec, const std::string& text, const std::string& what, int lo,
                 int hi) {
  errno = 0;
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || end == text.c_str() || *end != '\0' || errno == ERANGE || v < lo || v > hi) {
    throw std::invalid_argument("source '" + spec + "': " + what + " '" + text +
                                "' is not an integer in " + std::to_string(lo) + ".." +
                                std::to_string(hi));
  }
  return static_cast<int>(v);
}

[[noreturn]] void Malformed(const std::string& spec, const std::string& why) {
  throw std::invalid_argument("source '" + spec + "': " + why + "; accepted forms:\n" +
                              SourceSpecHelp());
}

}  // namespace

std::string SourceOptions::Validate() const {
  if (std::isnan(rate)) return "rate must be a number";
  for (const std::string& e : {encoder.Validate(), openni2.Validate(), v4l2.Validate()}) {
    if (!e.empty()) return e;
  }
  if (default_baud <= 0) return "default_baud must be positive";
  return "";
}

std::string SourceSpecHelp() {
  return "  replay:RUN                 replay a run directory (--rate R: 1 = sensor time)\n"
         "  rosbag:BAG                 replay a ROS 1 bag (imported first; --calibration, "
         "--landmarks)\n"
         "  udp:PORT | udp:HOST:PORT   wheel encoders over UDP (line protocol), bound to HOST\n"
         "  serial:PATH[@BAUD]         wheel encoders over a serial port (default 115200 baud)\n"
         "  openni2 | openni2:URI      OpenNI2 depth camera (URI: device URI or .oni file)\n"
         "  v4l2:/dev/videoN | v4l2:N  colour camera (V4L2)\n"
         "  sim:SCENARIO               the simulator in real time\n";
}

std::unique_ptr<Source> OpenSource(const std::string& spec, const SourceOptions& options) {
  const std::string invalid = options.Validate();
  if (!invalid.empty()) throw std::invalid_argument("source options: " + invalid);
  if (StartsWith(spec, "sim:")) return nullptr;
  if (StartsWith(spec, "replay:")) {
    const std::string dir = spec.substr(7);
    if (dir.empty()) Malformed(spec, "replay needs a run directory");
    return std::make_unique<ReplaySource>(RunReader::Open(dir, options.run), options.rate);
  }
  if (StartsWith(spec, "udp:")) {
    const std::string rest = spec.substr(4);
    const size_t colon = rest.rfind(':');
    const std::string host = colon == std::string::npos ? "" : rest.substr(0, colon);
    const std::string port = colon == std::string::npos ? rest : rest.substr(colon + 1);
    if (port.empty()) Malformed(spec, "udp needs a port");
    return std::make_unique<UdpEncoderSource>(host, ParseSpecInt(spec, port, "port", 0, 65535),
                                              options.encoder);
  }
  if (StartsWith(spec, "serial:")) {
    const std::string rest = spec.substr(7);
    const size_t at = rest.rfind('@');
    const std::string path = at == std::string::npos ? rest : rest.substr(0, at);
    if (path.empty()) Malformed(spec, "serial needs a device path");
    const int baud = at == std::string::npos
                         ? options.default_baud
                         : ParseSpecInt(spec, rest.substr(at + 1), "baud rate", 1, 4000000);
    return std::make_unique<SerialEncoderSource>(path, baud, options.encoder);
  }
  if (spec == "openni2" || StartsWith(spec, "openni2:")) {
    if (!OpenNI2Available()) {
      throw std::runtime_error("source '" + spec +
                               "': tofslam was built without OpenNI2 (install libopenni2-dev and "
                               "reconfigure)");
    }
    OpenNI2Options o = options.openni2;
    if (spec.size() > 8) o.uri = spec.substr(8);
    return std::make_unique<OpenNI2Source>(o);
  }
  if (StartsWith(spec, "v4l2:")) {
    const std::string device = spec.substr(5);
    if (device.empty()) Malformed(spec, "v4l2 needs a device path or index");
    return std::make_unique<V4l2ColorSource>(device, options.v4l2);
  }
  Malformed(spec, "unknown source");
}

}  // namespace tofslam
