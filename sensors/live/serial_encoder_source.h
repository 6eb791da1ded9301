// Wheel encoders over a serial port (USB-serial adapter of a microcontroller): the encoder line
// protocol (sensors/live/encoder_line_protocol.h) on a raw 8N1 line at the given baud rate.
#pragma once

#include <atomic>
#include <deque>
#include <mutex>
#include <string>

#include "sensors/live/encoder_line_protocol.h"
#include "sensors/live/source.h"

namespace tofslam {

class SerialEncoderSource : public Source {
 public:
  // Opens `path` (e.g. /dev/ttyUSB0) in raw mode, 8N1, no flow control, at `baud` (one of the
  // standard rates 1200 ... 4000000). Throws std::runtime_error naming the path when the device
  // cannot be opened or configured, std::invalid_argument for an unsupported baud rate.
  SerialEncoderSource(const std::string& path, int baud,
                      const EncoderProtocolOptions& options = {});
  ~SerialEncoderSource() override;
  SerialEncoderSource(const SerialEncoderSource&) = delete;
  SerialEncoderSource& operator=(const SerialEncoderSource&) = delete;

  std::string Name() const override;
  // Waits for complete lines (polling every 50 ms for Stop()). Returns false after Stop() or when
  // the device goes away (unplugged, or the other end of a pty closed); end_reason() says which.
  bool Next(SourceEvent* event) override;
  void Stop() override;
  bool ProvidesEncoders() const override { return true; }
  bool ProvidesDepth() const override { return false; }
  bool ProvidesColor() const override { return false; }
  std::optional<EncoderStreamStats> LineStats() const override { return stats(); }

  EncoderStreamStats stats() const;  // thread-safe copy
  std::string end_reason() const;    // empty while running

 private:
  std::string path_;
  int baud_;
  int fd_ = -1;
  std::atomic<bool> stopped_{false};
  mutable std::mutex mutex_;  // guards decoder_ stats and end_reason_
  EncoderStreamDecoder decoder_;
  std::string end_reason_;
  std::deque<std::pair<EncoderSample, double>> pending_;
};

}  // namespace tofslam
