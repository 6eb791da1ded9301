// Colour JPEG decoding straight to RGB with libjpeg(-turbo). OpenCV's imdecode returns BGR after a
// scalar channel swap of its own, and the caller then swapped back: two passes over every pixel
// for nothing (two thirds of the time of a 640x480 frame). Same pixels as imdecode.
#pragma once

#include <cstddef>
#include <string>

#include "sensors/image.h"

namespace tofslam {

// Decodes a baseline or progressive JPEG (grey, YCbCr or RGB) into RGB. Throws InputError naming
// `path` with libjpeg's message on corrupt data, including the data errors libjpeg only warns
// about (a corrupt scan would otherwise give garbage rows).
ImageRgb8 DecodeJpegRgb(const std::string& path, const unsigned char* data, size_t size);
// Decodes a grey JPEG (8-bit values kept as they are); a colour JPEG is an InputError.
ImageU16 DecodeJpegGray(const std::string& path, const unsigned char* data, size_t size);

}  // namespace tofslam
