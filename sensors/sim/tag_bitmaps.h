// The tag36h11 bitmaps from libapriltag itself (apriltag_to_image), so the real detector decodes
// the rendered tags. Kept out of the other headers so AprilTag stays private to tofslam_sim.
#pragma once

#include <cstdint>
#include <vector>

namespace tofslam::sim {

// Number of ids in tag36h11 (587).
int Tag36h11Count();
// Bitmap edge in cells (10 for tag36h11: white ring, black ring, 6x6 data).
int Tag36h11BitmapSize();
// Edge of the black square in cells (8): AprilTag's tagsize spans this.
int Tag36h11BlackEdgeCells();
// size*size grey values (0 black, 255 white), row-major, row 0 at the top of the printed tag.
// An id outside [0, count) gives an empty vector.
std::vector<uint8_t> Tag36h11Bitmap(int id);

}  // namespace tofslam::sim
