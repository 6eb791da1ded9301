#include "apps/pipeline/bag_replay.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "sensors/io/rosbag/rosbag_import.h"

namespace tofslam::pipeline {

namespace fs = std::filesystem;

BagReplayDir::BagReplayDir(const std::string& bag, const std::string& calibration,
                           const std::string& landmarks) {
  tmp_dir_ = (fs::temp_directory_path() / ("tofslam-bag-" + std::to_string(::getpid()))).string();
  fs::remove_all(tmp_dir_);
  fs::create_directories(tmp_dir_);
  run_dir_ = tmp_dir_ + "/run";
  RosbagImportOptions o;
  o.calibration_yaml = calibration;
  o.landmarks_yaml = landmarks;
  o.progress = [](size_t done, size_t total) {
    std::fprintf(stderr, "\rslam_live: reading the bag, %zu/%zu messages", done, total);
    if (done == total) std::fprintf(stderr, "\n");
  };
  try {
    ImportRosbag(bag, run_dir_, o);
  } catch (...) {
    std::error_code ec;
    fs::remove_all(tmp_dir_, ec);
    throw;
  }
}

BagReplayDir::~BagReplayDir() {
  std::error_code ec;
  fs::remove_all(tmp_dir_, ec);
}

}  // namespace tofslam::pipeline
