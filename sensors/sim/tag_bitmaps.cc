#include "sensors/sim/tag_bitmaps.h"

#include <apriltag/apriltag.h>
#include <apriltag/common/image_u8.h>
#include <apriltag/tag36h11.h>

#include <mutex>

namespace tofslam::sim {

namespace {

apriltag_family_t* Family() {
  // Created once and kept for the process lifetime (the family is immutable).
  static apriltag_family_t* family = tag36h11_create();
  return family;
}

}  // namespace

int Tag36h11Count() { return static_cast<int>(Family()->ncodes); }
int Tag36h11BitmapSize() { return Family()->total_width; }
int Tag36h11BlackEdgeCells() { return Family()->width_at_border; }

std::vector<uint8_t> Tag36h11Bitmap(int id) {
  if (id < 0 || id >= Tag36h11Count()) return {};
  static std::mutex mutex;  // apriltag_to_image is not documented as thread-safe
  std::lock_guard<std::mutex> lock(mutex);
  image_u8_t* im = apriltag_to_image(Family(), id);
  std::vector<uint8_t> out(static_cast<size_t>(im->width) * im->height);
  for (int y = 0; y < im->height; ++y) {
    for (int x = 0; x < im->width; ++x) {
      out[static_cast<size_t>(y) * im->width + x] = im->buf[y * im->stride + x];
    }
  }
  image_u8_destroy(im);
  return out;
}

}  // namespace tofslam::sim
