#include "sensors/io/jpeg_decoder.h"

#include <algorithm>
#include <csetjmp>
#include <cstddef>
#include <cstdio>
#include <vector>

#include "sensors/input_error.h"
#include "sensors/io/jpeg_error.h"

namespace tofslam {
namespace {

using jpeg::ErrorManager;
using jpeg::OnError;

// Warnings (level -1) are corrupt data libjpeg decodes around: an error here.
void OnMessage(j_common_ptr info, int level) {
  if (level < 0) OnError(info);
}

// The decoding proper, with no C++ object that needs destroying between setjmp and longjmp: the
// pixels live in the caller and are only resized here. `components` 3 asks for RGB, 1 for grey
// (only from a grey JPEG).
bool Decode(const unsigned char* data, size_t size, int components, std::vector<uint8_t>* pixels,
            int* width, int* height, ErrorManager* err) {
  jpeg_decompress_struct info;
  info.err = jpeg_std_error(&err->pub);
  err->pub.error_exit = OnError;
  err->pub.emit_message = OnMessage;
  if (setjmp(err->jump)) {
    jpeg_destroy_decompress(&info);
    return false;
  }
  jpeg_create_decompress(&info);
  jpeg_mem_src(&info, data, static_cast<unsigned long>(size));
  jpeg_read_header(&info, TRUE);
  info.out_color_space = components == 3 ? JCS_RGB : JCS_GRAYSCALE;
  if (components == 1 && info.jpeg_color_space != JCS_GRAYSCALE) {
    std::snprintf(err->message, sizeof(err->message), "a colour JPEG, not a grey one");
    jpeg_destroy_decompress(&info);
    return false;
  }
  jpeg_start_decompress(&info);
  if (info.output_components != components) {
    std::snprintf(err->message, sizeof(err->message), "decoder gives %d channels, not %d",
                  info.output_components, components);
    jpeg_destroy_decompress(&info);
    return false;
  }
  *width = static_cast<int>(info.output_width);
  *height = static_cast<int>(info.output_height);
  pixels->resize(static_cast<size_t>(*width) * *height * components);
  const size_t stride = static_cast<size_t>(*width) * components;
  while (info.output_scanline < info.output_height) {
    JSAMPROW row = pixels->data() + info.output_scanline * stride;
    jpeg_read_scanlines(&info, &row, 1);
  }
  jpeg_finish_decompress(&info);
  jpeg_destroy_decompress(&info);
  return true;
}

}  // namespace

ImageRgb8 DecodeJpegRgb(const std::string& path, const unsigned char* data, size_t size) {
  ErrorManager err;
  ImageRgb8 out;
  if (!Decode(data, size, 3, &out.data, &out.width, &out.height, &err))
    throw InputError(path, 0, std::string("corrupt JPEG: ") + err.message);
  return out;
}

ImageU16 DecodeJpegGray(const std::string& path, const unsigned char* data, size_t size) {
  ErrorManager err;
  std::vector<uint8_t> gray;
  int width = 0, height = 0;
  if (!Decode(data, size, 1, &gray, &width, &height, &err))
    throw InputError(path, 0, std::string("grey JPEG expected: ") + err.message);
  ImageU16 out(width, height);
  std::copy(gray.begin(), gray.end(), out.data.begin());
  return out;
}

}  // namespace tofslam
