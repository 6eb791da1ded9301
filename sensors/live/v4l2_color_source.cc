#include "sensors/live/v4l2_color_source.h"

#include <cmath>
#include <cstring>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <stdexcept>

namespace tofslam {

struct V4l2ColorSource::Capture {
  cv::VideoCapture cap;
};

std::string V4l2ColorOptions::Validate() const {
  if (width_px < 0 || height_px < 0) return "width_px and height_px must be >= 0";
  if (!(fps >= 0.0) || !std::isfinite(fps)) return "fps must be >= 0";
  if (!std::isfinite(time_offset_s)) return "time_offset_s must be finite";
  if (buffer_frames < 1) return "buffer_frames must be at least 1";
  return "";
}

namespace {

bool IsIndex(const std::string& s) {
  if (s.empty() || s.size() > 3) return false;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
  }
  return true;
}

}  // namespace

V4l2ColorSource::V4l2ColorSource(const std::string& device, const V4l2ColorOptions& options)
    : device_(device), options_(options), capture_(std::make_unique<Capture>()) {
  const std::string invalid = options.Validate();
  if (!invalid.empty()) throw std::invalid_argument("v4l2 options: " + invalid);
  bool opened = false;
  try {
    opened = IsIndex(device) ? capture_->cap.open(std::stoi(device), cv::CAP_V4L2)
                             : capture_->cap.open(device, cv::CAP_V4L2);
  } catch (const cv::Exception& e) {
    throw std::runtime_error("v4l2: cannot open " + device + " (" + e.what() + ")");
  }
  if (!opened || !capture_->cap.isOpened()) {
    const std::string what =
        IsIndex(device) ? "/dev/video" + device + " (index " + device + ")" : device;
    throw std::runtime_error("v4l2: cannot open " + what +
                             " (no such V4L2 capture device, or it is busy; list cameras with "
                             "'v4l2-ctl --list-devices')");
  }
  if (options.width_px > 0) capture_->cap.set(cv::CAP_PROP_FRAME_WIDTH, options.width_px);
  if (options.height_px > 0) capture_->cap.set(cv::CAP_PROP_FRAME_HEIGHT, options.height_px);
  if (options.fps > 0) capture_->cap.set(cv::CAP_PROP_FPS, options.fps);
  thread_ = std::thread([this] { CaptureLoop(); });
}

V4l2ColorSource::~V4l2ColorSource() {
  Stop();
  if (thread_.joinable()) thread_.join();
}

void V4l2ColorSource::CaptureLoop() {
  cv::Mat bgr, rgb;
  while (!stop_capture_.load()) {
    if (!capture_->cap.read(bgr) || bgr.empty()) break;  // the camera stopped delivering
    const double arrival = SteadyNowS();
    ColorImage image;
    image.stamp = arrival + options_.time_offset_s;
    if (bgr.channels() == 1) {
      cv::cvtColor(bgr, rgb, cv::COLOR_GRAY2RGB);
    } else {
      cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    }
    image.image = ImageRgb8(rgb.cols, rgb.rows);
    for (int y = 0; y < rgb.rows; ++y) {
      std::memcpy(image.image.px(0, y), rgb.ptr<uint8_t>(y), static_cast<size_t>(rgb.cols) * 3);
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      frames_.push_back(std::move(image));
      arrivals_.push_back(arrival);
      while (frames_.size() > options_.buffer_frames) {
        frames_.pop_front();
        arrivals_.pop_front();
        ++dropped_;
      }
    }
    ready_.notify_all();
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ended_ = true;
  }
  ready_.notify_all();
}

bool V4l2ColorSource::Next(SourceEvent* event) {
  std::unique_lock<std::mutex> lock(mutex_);
  ready_.wait(lock, [this] { return stopped_ || !frames_.empty() || ended_; });
  if (stopped_ || frames_.empty()) return false;
  SourceEvent out;
  out.type = EventType::kColor;
  out.color = std::move(frames_.front());
  out.stamp = out.color.stamp;
  out.arrival_wall_s = arrivals_.front();
  frames_.pop_front();
  arrivals_.pop_front();
  *event = std::move(out);
  return true;
}

void V4l2ColorSource::Stop() {
  stop_capture_.store(true);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopped_ = true;
  }
  ready_.notify_all();
}

}  // namespace tofslam
