// PNG/JPEG reading with validation (missing, corrupt, truncated, wrong bit depth or size) and
// atomic PNG writing. Errors are InputError naming the image file.
#pragma once

#include <cstddef>
#include <string>

#include "sensors/image.h"

namespace tofslam {

// Width and height read from a PNG's IHDR chunk or a JPEG's SOF marker, before any decoding, so
// that a 20000x20000 image is rejected without allocating it.
struct ImageHeader {
  bool ok = false;
  std::string error;  // why not ok: not PNG/JPEG, no IHDR / SOF, a zero side
  int width = 0, height = 0;
};
ImageHeader ParseImageHeader(const unsigned char* data, size_t size);

// Largest image side any reader accepts (CameraIntrinsics::kMaxImageSidePx).
constexpr int kMaxImageSidePx = 16384;

// Reads a 16-bit single-channel PNG. expected_width/height of 0 skip the size check.
ImageU16 ReadDepthPng(const std::string& path, int expected_width = 0, int expected_height = 0);
// Reads an 8- or 16-bit single-channel image (8-bit values are kept as they are).
ImageU16 ReadGrayImage(const std::string& path, int expected_width = 0, int expected_height = 0);
// Reads a colour image (PNG or JPEG; grey images are expanded to RGB).
ImageRgb8 ReadColorImage(const std::string& path, int expected_width = 0, int expected_height = 0);

// Atomic writers (temporary name + rename). The format follows the extension (.png, .jpg).
void WritePng16(const std::string& path, const ImageU16& image);
void WriteGray8Png(const std::string& path, const ImageU16& image);  // values clamped to 255
void WriteColorImage(const std::string& path, const ImageRgb8& image);

}  // namespace tofslam
