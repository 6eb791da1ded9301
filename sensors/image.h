// Images as plain value types, so that the stamped measurement types carry no library types
// (the backend must not see OpenCV). The frontend wraps them in cv::Mat without copying.
#pragma once

#include <cstdint>
#include <vector>

namespace tofslam {

// Single-channel 16-bit image (depth in PNG units, or amplitude). Row-major.
struct ImageU16 {
  int width = 0;
  int height = 0;
  std::vector<uint16_t> data;

  ImageU16() = default;
  ImageU16(int w, int h, uint16_t fill = 0)
      : width(w), height(h), data(static_cast<size_t>(w) * h, fill) {}
  bool empty() const { return data.empty(); }
  uint16_t at(int x, int y) const { return data[static_cast<size_t>(y) * width + x]; }
  uint16_t& at(int x, int y) { return data[static_cast<size_t>(y) * width + x]; }
};

// 8-bit colour image, interleaved R G B (not OpenCV's BGR). Row-major.
struct ImageRgb8 {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> data;

  ImageRgb8() = default;
  ImageRgb8(int w, int h) : width(w), height(h), data(static_cast<size_t>(w) * h * 3, 0) {}
  bool empty() const { return data.empty(); }
  const uint8_t* px(int x, int y) const { return &data[(static_cast<size_t>(y) * width + x) * 3]; }
  uint8_t* px(int x, int y) { return &data[(static_cast<size_t>(y) * width + x) * 3]; }
};

}  // namespace tofslam
