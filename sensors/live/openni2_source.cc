#include "sensors/live/openni2_source.h"

#include <cmath>
#include <cstring>
#include <mutex>
#include <stdexcept>

#include "sensors/live/device_clock.h"

#ifdef TOFSLAM_HAVE_OPENNI2
#include <OpenNI.h>
#endif

namespace tofslam {

std::string OpenNI2Options::Validate() const {
  if (width_px < 0 || height_px < 0 || fps < 0) return "width_px, height_px and fps must be >= 0";
  if (!std::isfinite(time_offset_s)) return "time_offset_s must be finite";
  return "";
}

#ifndef TOFSLAM_HAVE_OPENNI2

bool OpenNI2Available() { return false; }

struct OpenNI2Source::Impl {};

OpenNI2Source::OpenNI2Source(const OpenNI2Options&) {
  throw std::runtime_error(
      "openni2: tofslam was built without OpenNI2 (install libopenni2-dev and reconfigure)");
}
OpenNI2Source::~OpenNI2Source() = default;
std::string OpenNI2Source::Name() const { return "openni2"; }
bool OpenNI2Source::Next(SourceEvent*) { return false; }
void OpenNI2Source::Stop() { stopped_.store(true); }
bool OpenNI2Source::ProvidesColor() const { return false; }
CameraIntrinsics OpenNI2Source::DepthIntrinsics() const { return {}; }
CameraIntrinsics OpenNI2Source::ColorIntrinsics() const { return {}; }

#else

bool OpenNI2Available() { return true; }

namespace {

constexpr int kWaitMs = 50;  // Stop() latency bound

// OpenNI2's message, on one line (it comes with tabs and a trailing newline).
std::string ExtendedError() {
  const char* e = openni::OpenNI::getExtendedError();
  std::string out;
  for (const char* c = e; c != nullptr && *c != '\0'; ++c) {
    const bool space = *c == '\n' || *c == '\t' || *c == '\r' || *c == ' ';
    if (space) {
      if (!out.empty() && out.back() != ' ') out.push_back(' ');
    } else {
      out.push_back(*c);
    }
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out.empty() ? std::string("no details from OpenNI2") : out;
}

// The supported mode closest to the request with one of the wanted pixel formats.
bool PickMode(const openni::SensorInfo* info, std::initializer_list<openni::PixelFormat> formats,
              const OpenNI2Options& o, openni::VideoMode* mode) {
  if (info == nullptr) return false;
  const openni::Array<openni::VideoMode>& modes = info->getSupportedVideoModes();
  bool found = false;
  double best = 0.0;
  for (int i = 0; i < modes.getSize(); ++i) {
    const openni::VideoMode& m = modes[i];
    bool format_ok = false;
    for (openni::PixelFormat f : formats) format_ok = format_ok || m.getPixelFormat() == f;
    if (!format_ok) continue;
    // Prefer the requested size and rate; without a request, 640x480 at 30 Hz.
    const int w = o.width_px > 0 ? o.width_px : 640;
    const int h = o.height_px > 0 ? o.height_px : 480;
    const int fps = o.fps > 0 ? o.fps : 30;
    const double cost = std::abs(m.getResolutionX() - w) + std::abs(m.getResolutionY() - h) +
                        10.0 * std::abs(m.getFps() - fps);
    if (!found || cost < best) {
      found = true;
      best = cost;
      *mode = m;
    }
  }
  return found;
}

CameraIntrinsics FromFov(const openni::VideoStream& s) {
  CameraIntrinsics k;
  if (!s.isValid()) return k;
  const openni::VideoMode m = s.getVideoMode();
  k.width_px = m.getResolutionX();
  k.height_px = m.getResolutionY();
  k.fx_px = 0.5 * k.width_px / std::tan(0.5 * s.getHorizontalFieldOfView());
  k.fy_px = 0.5 * k.height_px / std::tan(0.5 * s.getVerticalFieldOfView());
  k.cx_px = 0.5 * (k.width_px - 1);
  k.cy_px = 0.5 * (k.height_px - 1);
  return k;
}

// OpenNI2 is initialized once per process and never shut down: shutdown() unloads the drivers
// (PS1080, PSLink, OniFile), which leak their allocations (thousands, reported by LeakSanitizer as
// unattributable), and initializing again costs ~0.3 s per source. Devices and streams are still
// closed per source.
bool InitializeOpenNIOnce(std::string* error) {
  static std::once_flag once;
  static bool ok = false;
  static std::string message;
  std::call_once(once, [] {
    ok = openni::OpenNI::initialize() == openni::STATUS_OK;
    if (!ok) message = ExtendedError();
  });
  *error = message;
  return ok;
}

}  // namespace

struct OpenNI2Source::Impl {
  OpenNI2Options options;
  openni::Device device;
  openni::VideoStream depth, color;
  bool has_color = false;
  bool depth_100um = false;
  DeviceClockMapper clock;
  double last_depth_stamp = -1e300, last_color_stamp = -1e300;

  void OpenDevice();
  void StartDepth();
  void StartColor();

  ~Impl() {
    if (color.isValid()) {
      color.stop();
      color.destroy();
    }
    if (depth.isValid()) {
      depth.stop();
      depth.destroy();
    }
    if (device.isValid()) device.close();
  }
};

// The device at options.uri, or the first one listed.
void OpenNI2Source::Impl::OpenDevice() {
  if (options.uri.empty()) {
    openni::Array<openni::DeviceInfo> devices;
    openni::OpenNI::enumerateDevices(&devices);
    if (devices.getSize() == 0) {
      throw std::runtime_error(
          "openni2: no device found (no OpenNI2 depth camera is connected; check the USB cable, "
          "the udev permissions and that the driver for it is in OpenNI2/Drivers)");
    }
    if (device.open(openni::ANY_DEVICE) != openni::STATUS_OK) {
      throw std::runtime_error(
          "openni2: no device found (a device is listed but cannot be opened: " + ExtendedError() +
          ")");
    }
  } else if (device.open(options.uri.c_str()) != openni::STATUS_OK) {
    throw std::runtime_error("openni2: no device found (cannot open '" + options.uri +
                             "': " + ExtendedError() + ")");
  }
}

// Depth in 1 mm or 100 um pixels, in the mode closest to the options.
void OpenNI2Source::Impl::StartDepth() {
  if (!device.hasSensor(openni::SENSOR_DEPTH) ||
      depth.create(device, openni::SENSOR_DEPTH) != openni::STATUS_OK) {
    throw std::runtime_error("openni2: the device has no usable depth sensor (" + ExtendedError() +
                             ")");
  }
  openni::VideoMode mode;
  if (PickMode(device.getSensorInfo(openni::SENSOR_DEPTH),
               {openni::PIXEL_FORMAT_DEPTH_1_MM, openni::PIXEL_FORMAT_DEPTH_100_UM}, options,
               &mode)) {
    depth.setVideoMode(mode);  // a refused mode keeps the default, checked below
  }
  const openni::PixelFormat depth_format = depth.getVideoMode().getPixelFormat();
  if (depth_format != openni::PIXEL_FORMAT_DEPTH_1_MM &&
      depth_format != openni::PIXEL_FORMAT_DEPTH_100_UM) {
    throw std::runtime_error("openni2: the depth stream offers neither 1 mm nor 100 um pixels");
  }
  depth_100um = depth_format == openni::PIXEL_FORMAT_DEPTH_100_UM;
  if (depth.start() != openni::STATUS_OK) {
    throw std::runtime_error("openni2: cannot start the depth stream (" + ExtendedError() + ")");
  }
}

// Colour when asked for and offered, synchronized (and registered) with depth.
void OpenNI2Source::Impl::StartColor() {
  openni::VideoMode mode;
  if (options.color && device.hasSensor(openni::SENSOR_COLOR) &&
      color.create(device, openni::SENSOR_COLOR) == openni::STATUS_OK) {
    if (PickMode(device.getSensorInfo(openni::SENSOR_COLOR), {openni::PIXEL_FORMAT_RGB888}, options,
                 &mode)) {
      color.setVideoMode(mode);
    }
    // Colour is optional: without RGB888 or when it does not start, run depth only.
    has_color = color.getVideoMode().getPixelFormat() == openni::PIXEL_FORMAT_RGB888 &&
                color.start() == openni::STATUS_OK;
    if (!has_color) color.destroy();
  }
  if (has_color) device.setDepthColorSyncEnabled(true);
  if (options.register_depth_to_color && has_color &&
      device.isImageRegistrationModeSupported(openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR)) {
    device.setImageRegistrationMode(openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR);
  }
}

OpenNI2Source::OpenNI2Source(const OpenNI2Options& options) : impl_(std::make_unique<Impl>()) {
  const std::string invalid = options.Validate();
  if (!invalid.empty()) throw std::invalid_argument("openni2 options: " + invalid);
  impl_->options = options;
  std::string init_error;
  if (!InitializeOpenNIOnce(&init_error)) {
    throw std::runtime_error("openni2: initialization failed (" + init_error + ")");
  }
  impl_->OpenDevice();
  impl_->StartDepth();
  impl_->StartColor();
}

OpenNI2Source::~OpenNI2Source() = default;

std::string OpenNI2Source::Name() const {
  return impl_->options.uri.empty() ? "openni2" : "openni2:" + impl_->options.uri;
}

bool OpenNI2Source::ProvidesColor() const { return impl_->has_color; }

CameraIntrinsics OpenNI2Source::DepthIntrinsics() const { return FromFov(impl_->depth); }
CameraIntrinsics OpenNI2Source::ColorIntrinsics() const {
  return impl_->has_color ? FromFov(impl_->color) : CameraIntrinsics{};
}

bool OpenNI2Source::Next(SourceEvent* event) {
  Impl& s = *impl_;
  openni::VideoStream* streams[2] = {&s.depth, &s.color};
  const int count = s.has_color ? 2 : 1;
  openni::VideoFrameRef frame;
  while (!stopped_.load()) {
    int ready = -1;
    const openni::Status st = openni::OpenNI::waitForAnyStream(streams, count, &ready, kWaitMs);
    if (st == openni::STATUS_TIME_OUT) continue;
    if (st != openni::STATUS_OK || ready < 0) {
      throw std::runtime_error("openni2: waiting for frames failed (" + ExtendedError() + ")");
    }
    if (streams[ready]->readFrame(&frame) != openni::STATUS_OK || !frame.isValid()) continue;
    const double arrival = SteadyNowS();
    double stamp = s.clock.Map(1e-6 * static_cast<double>(frame.getTimestamp()), arrival) +
                   s.options.time_offset_s;
    const int w = frame.getWidth(), h = frame.getHeight();
    const auto* bytes = static_cast<const uint8_t*>(frame.getData());
    SourceEvent out;
    out.arrival_wall_s = arrival;
    if (ready == 0) {
      if (stamp <= s.last_depth_stamp) stamp = s.last_depth_stamp + 1e-6;
      s.last_depth_stamp = stamp;
      out.type = EventType::kDepth;
      out.depth.stamp = stamp;
      out.depth.depth = ImageU16(w, h);
      for (int y = 0; y < h; ++y) {
        const auto* row = reinterpret_cast<const uint16_t*>(bytes + y * frame.getStrideInBytes());
        for (int x = 0; x < w; ++x) {
          out.depth.depth.at(x, y) = s.depth_100um ? static_cast<uint16_t>(row[x] / 10) : row[x];
        }
      }
    } else {
      if (stamp <= s.last_color_stamp) stamp = s.last_color_stamp + 1e-6;
      s.last_color_stamp = stamp;
      out.type = EventType::kColor;
      out.color.stamp = stamp;
      out.color.image = ImageRgb8(w, h);
      for (int y = 0; y < h; ++y) {
        std::memcpy(out.color.image.px(0, y), bytes + y * frame.getStrideInBytes(),
                    static_cast<size_t>(w) * 3);
      }
    }
    out.stamp = stamp;
    *event = std::move(out);
    return true;
  }
  return false;
}

void OpenNI2Source::Stop() { stopped_.store(true); }

#endif  // TOFSLAM_HAVE_OPENNI2

}  // namespace tofslam
