// A colour camera through OpenCV's V4L2 capture (USB webcams, CSI cameras). Frames are converted
// to RGB and stamped with the receive clock (steady clock, sensors/live/source.h) plus an offset
// that accounts for the camera's exposure + transfer delay.
#pragma once

#include <atomic>
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "sensors/live/source.h"

namespace tofslam {

struct V4l2ColorOptions {
  int width_px = 0;  // requested frame size; 0 keeps the driver's default
  int height_px = 0;
  double fps = 0.0;            // requested rate; 0 keeps the driver's default
  double time_offset_s = 0.0;  // added to the receive time (negative: the frame is older)
  size_t buffer_frames = 2;    // frames kept when the consumer is slow (oldest dropped first)
  std::string Validate() const;
};

class V4l2ColorSource : public Source {
 public:
  // `device` is a path (/dev/video0) or an index ("0"). Throws std::runtime_error
  // "v4l2: cannot open DEVICE (...)" when the device cannot be opened.
  explicit V4l2ColorSource(const std::string& device, const V4l2ColorOptions& options = {});
  ~V4l2ColorSource() override;
  V4l2ColorSource(const V4l2ColorSource&) = delete;
  V4l2ColorSource& operator=(const V4l2ColorSource&) = delete;

  std::string Name() const override { return "v4l2:" + device_; }
  // Waits for the next frame; false after Stop() or when the camera stops delivering (unplugged).
  bool Next(SourceEvent* event) override;
  void Stop() override;
  bool ProvidesEncoders() const override { return false; }
  bool ProvidesDepth() const override { return false; }
  bool ProvidesColor() const override { return true; }

  size_t dropped_frames() const { return dropped_.load(); }

 private:
  struct Capture;  // the cv::VideoCapture, kept out of this header
  void CaptureLoop();

  std::string device_;
  V4l2ColorOptions options_;
  std::unique_ptr<Capture> capture_;
  // A capture thread blocks in VideoCapture::read (which cannot be interrupted) and hands frames
  // over through this small buffer, so Stop() returns Next() at once whatever the camera does.
  std::thread thread_;
  std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<ColorImage> frames_;
  std::deque<double> arrivals_;
  bool stopped_ = false;
  bool ended_ = false;
  std::atomic<bool> stop_capture_{false};
  std::atomic<size_t> dropped_{0};
};

}  // namespace tofslam
