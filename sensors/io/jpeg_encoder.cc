#include "sensors/io/jpeg_encoder.h"

#include <csetjmp>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "sensors/io/jpeg_error.h"

namespace tofslam {
namespace {

using jpeg::ErrorManager;
using jpeg::OnError;

// The encoding proper, with no C++ object that needs destroying between setjmp and longjmp. The
// compressed bytes land in a buffer libjpeg mallocs (jpeg_mem_dest); the caller frees it.
bool Encode(const uint8_t* pixels, int width, int height, JpegPixels order, int quality,
            unsigned char** buffer, unsigned long* size, ErrorManager* err) {
  jpeg_compress_struct info;
  info.err = jpeg_std_error(&err->pub);
  err->pub.error_exit = OnError;
  if (setjmp(err->jump)) {
    jpeg_destroy_compress(&info);
    return false;
  }
  jpeg_create_compress(&info);
  jpeg_mem_dest(&info, buffer, size);
  info.image_width = static_cast<JDIMENSION>(width);
  info.image_height = static_cast<JDIMENSION>(height);
  info.input_components = 3;
  info.in_color_space = order == JpegPixels::kBgr ? JCS_EXT_BGR : JCS_RGB;
  jpeg_set_defaults(&info);
  jpeg_set_quality(&info, quality, TRUE);
  jpeg_start_compress(&info, TRUE);
  const size_t stride = static_cast<size_t>(width) * 3;
  while (info.next_scanline < info.image_height) {
    JSAMPROW row = const_cast<uint8_t*>(pixels) + info.next_scanline * stride;
    jpeg_write_scanlines(&info, &row, 1);
  }
  jpeg_finish_compress(&info);
  jpeg_destroy_compress(&info);
  return true;
}

}  // namespace

std::vector<unsigned char> EncodeJpeg(const uint8_t* pixels, int width, int height,
                                      JpegPixels order, int quality) {
  if (width <= 0 || height <= 0 || quality < 0 || quality > 100) {
    throw std::invalid_argument("EncodeJpeg: bad size or quality");
  }
  ErrorManager err;
  unsigned char* buffer = nullptr;
  unsigned long size = 0;
  const bool ok = Encode(pixels, width, height, order, quality, &buffer, &size, &err);
  std::vector<unsigned char> out;
  if (ok) out.assign(buffer, buffer + size);
  std::free(buffer);
  if (!ok) throw std::runtime_error(std::string("JPEG encoding failed: ") + err.message);
  return out;
}

}  // namespace tofslam
