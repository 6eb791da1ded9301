#include "sensors/io/png_codec.h"

#include <png.h>
#include <zlib.h>

#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace tofslam {
namespace {

constexpr png_uint_32 kMaxSidePx = 16384;  // as kMaxImageSidePx (sensors/io/image_io.h)

// libpng reports errors through a callback that must not return: keep the message and jump back
// to the decoder's setjmp. Warnings (ancillary chunks with bad CRCs, ...) are ignored.
struct Status {
  char message[200] = {0};
};
[[noreturn]] void OnError(png_structp png, png_const_charp message) {
  auto* status = static_cast<Status*>(png_get_error_ptr(png));
  std::snprintf(status->message, sizeof(status->message), "%s", message);
  png_longjmp(png, 1);
}
void OnWarning(png_structp, png_const_charp) {}

struct Source {
  const unsigned char* data;
  size_t size, offset;
};
void ReadFromMemory(png_structp png, png_bytep out, png_size_t n) {
  auto* src = static_cast<Source*>(png_get_io_ptr(png));
  if (n > src->size - src->offset) png_error(png, "truncated PNG data");
  std::memcpy(out, src->data + src->offset, n);
  src->offset += n;
}

void WriteToMemory(png_structp png, png_bytep data, png_size_t n) {
  auto* out = static_cast<std::vector<unsigned char>*>(png_get_io_ptr(png));
  out->insert(out->end(), data, data + n);
}
void Flush(png_structp) {}

// The libpng transformations that give `mode`'s output from the stored colour type and depth.
void SetTransforms(png_structp png, png_infop info, PngDecode mode) {
  const int type = png_get_color_type(png, info);
  const int depth = png_get_bit_depth(png, info);
  if (type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if ((type & PNG_COLOR_MASK_COLOR) == 0 && depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if (type & PNG_COLOR_MASK_ALPHA) png_set_strip_alpha(png);
  if (mode == PngDecode::kRgb8) {
    if (depth == 16) png_set_strip_16(png);  // the high byte, as OpenCV's IMREAD_COLOR
    if ((type & PNG_COLOR_MASK_COLOR) == 0) png_set_gray_to_rgb(png);
  } else if (depth == 16) {
    png_set_swap(png);  // PNG stores big endian; host order out (x86 and ARM are little endian)
  }
}

// The decoding proper, with no C++ object that needs destroying between setjmp and longjmp (the
// output vectors live in the caller and are only resized here).
bool Decode(Source* src, PngDecode mode, DecodedPng* out, Status* status) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, status, OnError, OnWarning);
  if (png == nullptr) return false;
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {  // the whole condition: the only portable use of setjmp
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_set_user_limits(png, kMaxSidePx, kMaxSidePx);
  png_set_read_fn(png, src, ReadFromMemory);
  png_read_info(png, info);
  SetTransforms(png, info, mode);
  const int passes = png_set_interlace_handling(png);
  png_read_update_info(png, info);
  out->width = static_cast<int>(png_get_image_width(png, info));
  out->height = static_cast<int>(png_get_image_height(png, info));
  out->channels = png_get_channels(png, info);
  out->bit_depth = png_get_bit_depth(png, info);
  const size_t row_bytes = png_get_rowbytes(png, info);
  unsigned char* base;
  if (out->bit_depth == 16) {
    out->pixels16.assign(row_bytes / 2 * out->height, 0);
    base = reinterpret_cast<unsigned char*>(out->pixels16.data());
  } else {
    out->pixels8.assign(row_bytes * out->height, 0);
    base = out->pixels8.data();
  }
  for (int pass = 0; pass < passes; ++pass) {
    for (int y = 0; y < out->height; ++y) png_read_row(png, base + y * row_bytes, nullptr);
  }
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

bool Encode(const unsigned char* pixels, int width, int height, int channels, int bit_depth,
            std::vector<unsigned char>* out, Status* status) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, status, OnError, OnWarning);
  if (png == nullptr) return false;
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_write_struct(&png, nullptr);
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, out, WriteToMemory, Flush);
  png_set_IHDR(png, info, width, height, bit_depth,
               channels == 1 ? PNG_COLOR_TYPE_GRAY : PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
  png_set_compression_level(png, Z_BEST_SPEED);
  png_set_compression_strategy(png, Z_RLE);
  png_write_info(png, info);
  if (bit_depth == 16) png_set_swap(png);
  const size_t row_bytes = static_cast<size_t>(width) * channels * (bit_depth / 8);
  for (int y = 0; y < height; ++y) png_write_row(png, pixels + y * row_bytes);
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

}  // namespace

bool DecodePng(const unsigned char* data, size_t size, PngDecode mode, DecodedPng* out,
               std::string* error) {
  Source src{data, size, 0};
  Status status;
  if (Decode(&src, mode, out, &status)) return true;
  *error = status.message[0] != 0 ? status.message : "libpng could not start";
  return false;
}

std::vector<unsigned char> EncodePng(const void* pixels, int width, int height, int channels,
                                     int bit_depth) {
  if ((channels != 1 && channels != 3) || (bit_depth != 8 && bit_depth != 16) || width <= 0 ||
      height <= 0) {
    throw std::invalid_argument("EncodePng: unsupported image layout");
  }
  std::vector<unsigned char> out;
  Status status;
  if (!Encode(static_cast<const unsigned char*>(pixels), width, height, channels, bit_depth, &out,
              &status)) {
    throw std::runtime_error(std::string("PNG encoding failed: ") + status.message);
  }
  return out;
}

}  // namespace tofslam
