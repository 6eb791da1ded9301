// Wheel encoders over UDP: datagrams carrying one or more lines of the encoder line protocol
// (sensors/live/encoder_line_protocol.h). Bad lines are counted, never fatal.
#pragma once

#include <atomic>
#include <deque>
#include <mutex>
#include <string>

#include "sensors/live/encoder_line_protocol.h"
#include "sensors/live/source.h"

namespace tofslam {

class UdpEncoderSource : public Source {
 public:
  // Binds a UDP socket to host:port. host: "" or "0.0.0.0" = every interface, otherwise an IPv4
  // address of a local interface (or "localhost"); port 0 = any free port, see port(). Throws
  // std::invalid_argument for a bad host or port, std::runtime_error naming the address when it
  // cannot bind.
  UdpEncoderSource(const std::string& host, int port, const EncoderProtocolOptions& options = {});
  ~UdpEncoderSource() override;
  UdpEncoderSource(const UdpEncoderSource&) = delete;
  UdpEncoderSource& operator=(const UdpEncoderSource&) = delete;

  std::string Name() const override;
  // Waits for datagrams (polling every 50 ms for Stop()); a UDP stream has no end, so it returns
  // false only after Stop(). arrival_wall_s is the receive time of the datagram.
  bool Next(SourceEvent* event) override;
  void Stop() override;
  bool ProvidesEncoders() const override { return true; }
  bool ProvidesDepth() const override { return false; }
  bool ProvidesColor() const override { return false; }
  std::optional<EncoderStreamStats> LineStats() const override { return stats(); }

  int port() const { return port_; }  // the bound port
  // Thread-safe copy of the decoder's counters (for a status line).
  EncoderStreamStats stats() const;
  size_t datagrams() const { return datagrams_.load(); }

 private:
  std::string host_;
  int port_ = 0;
  int fd_ = -1;
  std::atomic<bool> stopped_{false};
  std::atomic<size_t> datagrams_{0};
  mutable std::mutex stats_mutex_;
  EncoderStreamDecoder decoder_;
  std::deque<std::pair<EncoderSample, double>> pending_;  // decoded, not yet returned
};

}  // namespace tofslam
