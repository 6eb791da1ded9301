// MR.CLAM folders (LoadMrclam): the first byte picks which of the five files the rest becomes;
// the others are small and valid.
#include <filesystem>

#include "backend/mrclam_dataset.h"
#include "sensors/input_error.h"
#include "test/fuzz/fuzz_common.h"

namespace {
const char* kFiles[] = {"Barcodes.dat", "Landmark_Groundtruth.dat", "Robot1_Odometry.dat",
                        "Robot1_Groundtruth.dat", "Robot1_Measurement.dat"};
const char* kValid[] = {"6 63\n7 25\n", "6 1.0 2.0 0 0\n7 3.0 1.0 0 0\n",
                        "10.0 0.1 0.0\n10.1 0.1 0.0\n", "10.0 0 0 0\n10.2 0.02 0 0\n",
                        "10.05 63 2.0 0.1\n"};

// The valid folder, written once.
const std::string& Folder() {
  static const std::string dir = [] {
    tofslam::fuzz::WriteFiles(tofslam::fuzz::ScratchDir(), kFiles, kValid, 5);
    return tofslam::fuzz::ScratchDir();
  }();
  return dir;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const std::string& dir = Folder();
  const size_t pick = data[0] % 5;
  const tofslam::fuzz::FuzzedFile input(dir + "/" + kFiles[pick], kValid[pick], data + 1, size - 1);
  try {
    const tofslam::backend::MrclamData d = tofslam::backend::LoadMrclam(dir, 1);
    Eigen::Vector3d xy_yaw;
    tofslam::backend::MrclamTruthAt(d, d.odometry.front().stamp, &xy_yaw);
  } catch (const tofslam::InputError&) {
  }
  return 0;
}
