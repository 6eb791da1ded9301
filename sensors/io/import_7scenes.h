// Converts the Microsoft 7-Scenes layout (frame-NNNNNN.{color.jpg,depth.png,pose.txt}, depth in
// millimetres with 0 and 65535 invalid, camera-to-world 4x4 poses) into a run directory.
#pragma once

#include <functional>
#include <string>

namespace tofslam {

struct Import7ScenesOptions {
  double rate_hz = 30.0;  // stamps are frame_number / rate_hz
  // Without camera-intrinsics.txt the import fails, unless this allows 7-Scenes' nominal
  // calibration (585 px, principal point at the centre).
  bool default_intrinsics = false;
  // Called after each frame with (done, total), for a progress line.
  std::function<void(size_t, size_t)> progress;
};

// Returns the number of frames imported. Throws InputError for invalid source files, a missing
// camera-intrinsics.txt (see default_intrinsics), implausible intrinsics, and a frame without a
// pose file when the first frame has one (all frames or none carry ground truth).
size_t Import7Scenes(const std::string& src_dir, const std::string& dst_dir,
                     const Import7ScenesOptions& options = {});

}  // namespace tofslam
