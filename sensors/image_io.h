// PNG/JPEG reading with validation (missing, corrupt, truncated, wrong bit depth or size) and
// atomic PNG writing. Errors are InputError naming the image file.
#pragma once

#include <string>

#include "sensors/image.h"

namespace tofslam {

// Reads a 16-bit single-channel PNG. expected_width/height of 0 skip the size check.
ImageU16 ReadDepthPng(const std::string& path, int expected_width = 0, int expected_height = 0);
// Reads an 8- or 16-bit single-channel image (8-bit values are kept as they are).
ImageU16 ReadGrayImage(const std::string& path, int expected_width = 0, int expected_height = 0);
// Reads a colour image (PNG or JPEG; grey images are expanded to RGB).
ImageRgb8 ReadColorImage(const std::string& path, int expected_width = 0,
                         int expected_height = 0);

// Atomic writers (temporary name + rename). The format follows the extension (.png, .jpg).
void WritePng16(const std::string& path, const ImageU16& image);
void WriteGray8Png(const std::string& path, const ImageU16& image);  // values clamped to 255
void WriteColorImage(const std::string& path, const ImageRgb8& image);

}  // namespace tofslam
