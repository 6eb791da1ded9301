// PNG decoding and encoding with libpng, in memory. tofslam's programs use libpng (and libjpeg,
// sensors/io/jpeg_*.h) directly instead of OpenCV's imgcodecs, whose 140 shared libraries cost
// every process about 0.1 s of start-up.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace tofslam {

// A decoded PNG: 8- or 16-bit samples, rows packed, 16-bit samples in host order.
struct DecodedPng {
  int width = 0, height = 0;
  int channels = 0;   // 1 (grey) or 3 (RGB)
  int bit_depth = 0;  // 8 or 16
  std::vector<uint8_t> pixels8;
  std::vector<uint16_t> pixels16;
};

// How to decode: kAsStored keeps grey as grey (1-, 2- and 4-bit expanded to 8) and any other
// colour type as 8- or 16-bit RGB; kRgb8 always gives 8-bit RGB. Alpha is dropped in both.
enum class PngDecode { kAsStored, kRgb8 };

// Decodes `size` bytes; false with libpng's message in *error on corrupt data.
bool DecodePng(const unsigned char* data, size_t size, PngDecode mode, DecodedPng* out,
               std::string* error);

// Encodes packed rows: channels 1 (grey) or 3 (RGB), bit_depth 8 (uint8_t samples) or 16
// (uint16_t samples, host order). Fast settings, as OpenCV's default: the Sub filter, zlib level 1
// with run-length matching.
std::vector<unsigned char> EncodePng(const void* pixels, int width, int height, int channels,
                                     int bit_depth);

}  // namespace tofslam
