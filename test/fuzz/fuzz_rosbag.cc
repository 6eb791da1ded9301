// A ROS 1 bag (ImportRosbag, sensors/io/rosbag/): the input is the bag file. A damaged bag must be
// an InputError naming the bag; anything else (a crash in our code or in librosbag, another
// exception, an allocation of what a damaged header announces) is a finding.
#include <filesystem>

#include "sensors/input_error.h"
#include "sensors/io/rosbag/rosbag_import.h"
#include "test/fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fs = std::filesystem;
  const std::string bag = tofslam::fuzz::WriteInput("input.bag", data, size);
  const std::string dst = tofslam::fuzz::ScratchDir() + "/run";
  std::error_code ec;
  fs::remove_all(dst, ec);
  try {
    tofslam::ImportRosbag(bag, dst);
  } catch (const tofslam::InputError&) {
    if (fs::exists(dst)) std::abort();  // a failed import must leave nothing behind
  }
  return 0;
}
