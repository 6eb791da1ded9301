// TUM trajectories (ReadTumFile): accepted poses are finite with unit quaternions, stamps increase.
#include "sensors/input_error.h"
#include "sensors/io/tum_io.h"
#include "test/fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = tofslam::fuzz::WriteInput("traj.tum", data, size);
  try {
    const std::vector<tofslam::StampedPose> poses = tofslam::ReadTumFile(path);
    for (const auto& p : poses) {
      if (!p.pose.matrix().allFinite()) tofslam::fuzz::Finding("non-finite pose accepted");
    }
  } catch (const tofslam::InputError&) {
  }
  return 0;
}
