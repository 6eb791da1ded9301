// JPEG encoding in memory with libjpeg(-turbo): the colour images a run stores and the live view's
// camera frames (OpenCV's imgcodecs is not linked into tofslam's programs: sensors/io/png_codec.h).
#pragma once

#include <cstdint>
#include <vector>

namespace tofslam {

enum class JpegPixels { kRgb, kBgr };

// Encodes packed 8-bit 3-channel rows at `quality` (0-100) with 4:2:0 chroma, as OpenCV's
// default. Throws std::runtime_error with libjpeg's message if it fails.
std::vector<unsigned char> EncodeJpeg(const uint8_t* pixels, int width, int height,
                                      JpegPixels order, int quality);

}  // namespace tofslam
