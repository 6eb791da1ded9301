// landmarks.yaml (LoadLandmarkMap).
#include "sensors/input_error.h"
#include "sensors/landmark_map.h"
#include "test/fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = tofslam::fuzz::WriteInput("landmarks.yaml", data, size);
  try {
    const tofslam::LandmarkMap m = tofslam::LoadLandmarkMap(path);
    if (!tofslam::IsAprilTagFamilyName(m.family)) tofslam::fuzz::Finding("unknown family accepted");
    for (const auto& [id, lm] : m.tags) {
      if (id < 0 || !(lm.size_m > 0) || !lm.T_world_tag.matrix().allFinite()) {
        tofslam::fuzz::Finding("invalid tag accepted");
      }
    }
  } catch (const tofslam::InputError&) {
  }
  return 0;
}
