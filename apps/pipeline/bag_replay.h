// slam_live --source rosbag:BAG: the bag is imported (sensors/io/rosbag/rosbag_import.h) into a
// temporary run directory, which then replays at sensor rate like replay:RUN; the directory is
// removed when this object goes.
#pragma once

#include <string>

namespace tofslam::pipeline {

class BagReplayDir {
 public:
  // calibration / landmarks: optional run.yaml template and landmarks.yaml (slam_live's
  // --calibration and --landmarks). Throws InputError for a bad bag.
  BagReplayDir(const std::string& bag, const std::string& calibration,
               const std::string& landmarks);
  ~BagReplayDir();
  BagReplayDir(const BagReplayDir&) = delete;
  BagReplayDir& operator=(const BagReplayDir&) = delete;
  const std::string& run_dir() const { return run_dir_; }

 private:
  std::string tmp_dir_, run_dir_;
};

}  // namespace tofslam::pipeline
