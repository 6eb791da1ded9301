#include "sensors/live/udp_encoder_source.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <vector>

namespace tofslam {

namespace {

constexpr int kPollMs = 50;  // Stop() latency bound
constexpr size_t kMaxDatagram = 65536;

std::string Address(const std::string& host, int port) {
  return (host.empty() ? std::string("0.0.0.0") : host) + ":" + std::to_string(port);
}

}  // namespace

UdpEncoderSource::UdpEncoderSource(const std::string& host, int port,
                                   const EncoderProtocolOptions& options)
    : host_(host), port_(port), decoder_(options) {
  const std::string invalid = options.Validate();
  if (!invalid.empty()) throw std::invalid_argument("udp encoder options: " + invalid);
  if (port < 0 || port > 65535) {
    throw std::invalid_argument("udp: port " + std::to_string(port) + " is not in 0..65535");
  }
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  if (host.empty()) {
    addr.sin_addr.s_addr = htonl(INADDR_ANY);
  } else if (host == "localhost") {
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  } else if (inet_pton(AF_INET, host.c_str(), &addr.sin_addr) != 1) {
    // Binding needs a local interface address; names are not resolved (no DNS on a robot).
    throw std::invalid_argument("udp: host '" + host +
                                "' is not an IPv4 address (use e.g. 0.0.0.0 or 127.0.0.1)");
  }
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0)
    throw std::runtime_error(std::string("udp: socket() failed: ") + std::strerror(errno));
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error("udp: cannot bind " + Address(host, port) + ": " + std::strerror(err));
  }
  sockaddr_in bound{};
  socklen_t len = sizeof(bound);
  if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&bound), &len) == 0) {
    port_ = ntohs(bound.sin_port);
  }
}

UdpEncoderSource::~UdpEncoderSource() {
  if (fd_ >= 0) ::close(fd_);
}

std::string UdpEncoderSource::Name() const { return "udp:" + Address(host_, port_); }

bool UdpEncoderSource::Next(SourceEvent* event) {
  std::vector<char> buffer;
  while (!stopped_.load()) {
    if (PopEncoderEvent(&pending_, event)) return true;
    pollfd p{fd_, POLLIN, 0};
    const int ready = ::poll(&p, 1, kPollMs);
    if (ready < 0 && errno != EINTR) {
      throw std::runtime_error(std::string("udp: poll() failed: ") + std::strerror(errno));
    }
    if (ready <= 0) continue;
    if (buffer.empty()) buffer.resize(kMaxDatagram);
    const ssize_t n = ::recvfrom(fd_, buffer.data(), buffer.size(), MSG_DONTWAIT, nullptr, nullptr);
    if (n < 0) continue;  // EAGAIN / EINTR / a transient ICMP error: wait again
    const double arrival = SteadyNowS();
    ++datagrams_;
    std::vector<EncoderSample> samples;
    {
      std::lock_guard<std::mutex> lock(stats_mutex_);
      decoder_.Feed(std::string_view(buffer.data(), static_cast<size_t>(n)), arrival, &samples);
      decoder_.EndMessage(arrival, &samples);  // a datagram ends its last line
    }
    for (const EncoderSample& s : samples) pending_.emplace_back(s, arrival);
  }
  return false;
}

void UdpEncoderSource::Stop() { stopped_.store(true); }

EncoderStreamStats UdpEncoderSource::stats() const {
  std::lock_guard<std::mutex> lock(stats_mutex_);
  return decoder_.stats();
}

}  // namespace tofslam
