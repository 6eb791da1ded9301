#include "sensors/io/jpeg_decoder.h"

#include <csetjmp>
#include <cstddef>
#include <cstdio>

// jpeglib.h needs size_t and FILE declared before it (the block above).
#include <jpeglib.h>

#include "sensors/input_error.h"

namespace tofslam {
namespace {

// libjpeg reports errors through a callback that must not return: jump back to the decoder with
// the message kept.
struct ErrorManager {
  jpeg_error_mgr pub;
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX] = {0};
};

[[noreturn]] void OnError(j_common_ptr info) {
  auto* err = reinterpret_cast<ErrorManager*>(info->err);
  err->pub.format_message(info, err->message);
  std::longjmp(err->jump, 1);
}

// Warnings (level -1) are corrupt data libjpeg decodes around: an error here.
void OnMessage(j_common_ptr info, int level) {
  if (level < 0) OnError(info);
}

// The decoding proper, with no C++ object that needs destroying between setjmp and longjmp.
bool Decode(const unsigned char* data, size_t size, ImageRgb8* out, ErrorManager* err) {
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
  info.out_color_space = JCS_RGB;
  jpeg_start_decompress(&info);
  if (info.output_components != 3) {
    std::snprintf(err->message, sizeof(err->message), "decoder gives %d channels, not 3",
                  info.output_components);
    jpeg_destroy_decompress(&info);
    return false;
  }
  // Resized here (the image lives in the caller, so no destructor is skipped by a longjmp).
  out->width = static_cast<int>(info.output_width);
  out->height = static_cast<int>(info.output_height);
  out->data.resize(static_cast<size_t>(out->width) * out->height * 3);
  const size_t stride = static_cast<size_t>(out->width) * 3;
  while (info.output_scanline < info.output_height) {
    JSAMPROW row = out->data.data() + info.output_scanline * stride;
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
  if (!Decode(data, size, &out, &err))
    throw InputError(path, 0, std::string("corrupt JPEG: ") + err.message);
  return out;
}

}  // namespace tofslam
