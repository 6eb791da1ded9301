// PNG / JPEG headers (ParseImageHeader) and, for headers of at most 64x64, the full validated
// readers (ReadDepthPng / ReadGrayImage / ReadColorImage through libpng and libjpeg): no crash,
// no allocation beyond the header's size, InputError for everything invalid.
#include "sensors/input_error.h"
#include "sensors/io/image_io.h"
#include "test/fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const tofslam::ImageHeader h = tofslam::ParseImageHeader(data, size);
  if (h.ok && (h.width <= 0 || h.height <= 0)) tofslam::fuzz::Finding("header with a zero side");
  if (!h.ok || h.width > 64 || h.height > 64) return 0;
  const std::string path = tofslam::fuzz::WriteInput("image.png", data, size);
  try {
    const tofslam::ImageU16 d = tofslam::ReadDepthPng(path);
    if (d.width != h.width || d.height != h.height)
      tofslam::fuzz::Finding("size differs from header");
  } catch (const tofslam::InputError&) {
  }
  try {
    tofslam::ReadGrayImage(path, h.width, h.height);
  } catch (const tofslam::InputError&) {
  }
  try {
    tofslam::ReadColorImage(path, h.width, h.height);
  } catch (const tofslam::InputError&) {
  }
  return 0;
}
