#include "sensors/live/serial_encoder_source.h"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <vector>

namespace tofslam {

namespace {

constexpr int kPollMs = 50;  // Stop() latency bound

speed_t BaudConstant(int baud) {
  switch (baud) {
    case 1200:
      return B1200;
    case 2400:
      return B2400;
    case 4800:
      return B4800;
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 230400:
      return B230400;
    case 460800:
      return B460800;
    case 500000:
      return B500000;
    case 921600:
      return B921600;
    case 1000000:
      return B1000000;
    case 2000000:
      return B2000000;
    case 4000000:
      return B4000000;
    default:
      throw std::invalid_argument(
          "serial: unsupported baud rate " + std::to_string(baud) +
          " (use 1200 2400 4800 9600 19200 38400 57600 115200 230400 460800 500000 921600 "
          "1000000 2000000 4000000)");
  }
}

}  // namespace

SerialEncoderSource::SerialEncoderSource(const std::string& path, int baud,
                                         const EncoderProtocolOptions& options)
    : path_(path), baud_(baud), decoder_(options) {
  const std::string invalid = options.Validate();
  if (!invalid.empty()) throw std::invalid_argument("serial encoder options: " + invalid);
  const speed_t speed = BaudConstant(baud);
  fd_ = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) {
    throw std::runtime_error("serial: cannot open " + path + ": " + std::strerror(errno));
  }
  termios tio{};
  if (::tcgetattr(fd_, &tio) != 0) {
    const int err = errno;
    ::close(fd_);
    throw std::runtime_error("serial: " + path +
                             " is not a serial port (tcgetattr: " + std::strerror(err) + ")");
  }
  // Raw 8N1: no echo, no line editing, no CR/LF translation (the decoder handles both endings).
  ::cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~(CSTOPB | CRTSCTS);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  ::cfsetispeed(&tio, speed);
  ::cfsetospeed(&tio, speed);
  if (::tcsetattr(fd_, TCSANOW, &tio) != 0) {
    const int err = errno;
    ::close(fd_);
    throw std::runtime_error("serial: cannot configure " + path + " at " + std::to_string(baud) +
                             " baud: " + std::strerror(err));
  }
  ::tcflush(fd_, TCIFLUSH);  // drop whatever queued up before we listened
}

SerialEncoderSource::~SerialEncoderSource() {
  if (fd_ >= 0) ::close(fd_);
}

std::string SerialEncoderSource::Name() const {
  return "serial:" + path_ + "@" + std::to_string(baud_);
}

bool SerialEncoderSource::Next(SourceEvent* event) {
  char buffer[4096];
  while (!stopped_.load()) {
    if (PopEncoderEvent(&pending_, event)) return true;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!end_reason_.empty()) return false;
    }
    pollfd p{fd_, POLLIN, 0};
    const int ready = ::poll(&p, 1, kPollMs);
    if (ready < 0 && errno != EINTR) {
      std::lock_guard<std::mutex> lock(mutex_);
      end_reason_ = std::string("poll failed: ") + std::strerror(errno);
      continue;
    }
    if (ready <= 0) continue;
    const ssize_t n = ::read(fd_, buffer, sizeof(buffer));
    const double arrival = SteadyNowS();
    if (n > 0) {
      std::vector<EncoderSample> samples;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        decoder_.Feed(std::string_view(buffer, static_cast<size_t>(n)), arrival, &samples);
      }
      for (const EncoderSample& s : samples) pending_.emplace_back(s, arrival);
      continue;
    }
    if (n < 0 && (errno == EAGAIN || errno == EINTR)) continue;
    // read() == 0 or EIO after POLLHUP: the device is gone (unplugged, pty master closed).
    std::lock_guard<std::mutex> lock(mutex_);
    end_reason_ = path_ + ": " + (n == 0 ? std::string("end of file") : std::strerror(errno));
  }
  return false;
}

void SerialEncoderSource::Stop() { stopped_.store(true); }

EncoderStreamStats SerialEncoderSource::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return decoder_.stats();
}

std::string SerialEncoderSource::end_reason() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return end_reason_;
}

}  // namespace tofslam
