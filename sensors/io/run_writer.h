// Writes a run directory (datasets/README.md). Images go to depth/, amplitude/, rgb/ as soon as
// they are added (each atomically); the index files and YAML are written by Close(), each to a
// temporary name first, so an interrupted writer leaves no half-written index.
// Streaming mode (slam_live --record): run.yaml is written first and every index line is
// appended and flushed right after its image is in place, so a recording killed at any moment
// (SIGKILL, power loss) is a valid run up to its last flushed line.
#pragma once

#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "sensors/calibration.h"
#include "sensors/io/tum_io.h"
#include "sensors/landmark_map.h"
#include "sensors/measurements.h"

namespace tofslam {

class RunWriter {
 public:
  // Creates dir (and its image folders). Throws std::runtime_error when it cannot.
  RunWriter(const std::string& dir, const RunConfig& config, bool streaming = false);
  ~RunWriter();
  RunWriter(const RunWriter&) = delete;
  RunWriter& operator=(const RunWriter&) = delete;

  void SetLandmarks(const LandmarkMap& map);  // written at once when streaming
  void AddEncoder(const EncoderSample& sample);
  // A reported odometry pose: written as its increment from the previous one
  // (sensors/io/odometry_increments.h).
  void AddOdometryPose(const OdometryPoseSample& sample);
  // Amplitude may be empty; when given it is written as an 8-bit PNG if every value fits.
  void AddDepth(const DepthFrame& frame);
  // Colour images are written as PNG (lossless) unless jpeg is requested.
  void AddColor(const ColorImage& image, bool jpeg = false);
  // Copies an existing image file (keeping its format) as the colour image at stamp.
  void AddColorFile(double stamp, const std::string& src_path);
  void AddGroundTruth(double stamp, const Eigen::Isometry3d& T);
  // Writes run.yaml, landmarks.yaml and the index files. Safe to call more than once.
  void Close();

  const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
  RunConfig config_;
  std::optional<LandmarkMap> landmarks_;
  // One index file: buffered text, or (streaming) an open file appended to line by line.
  struct Index {
    std::string name, header, text;
    std::FILE* file = nullptr;
  };
  void Append(Index* index, const std::string& line);
  void WriteIndex(const Index& index) const;

  bool streaming_ = false;
  Index odometry_{"odometry.txt", "# stamp left_ticks right_ticks [steering_rad]\n", "", nullptr};
  Index odometry_increments_{"odometry_increments.txt",
                             "# stamp dx dy dz qx qy qz qw [var_x var_y var_z var_roll var_pitch "
                             "var_yaw]\n",
                             "", nullptr};
  std::optional<Eigen::Isometry3d> last_T_odom_base_;
  Index depth_{"depth.txt", "# stamp path\n", "", nullptr};
  Index amplitude_{"amplitude.txt", "# stamp path\n", "", nullptr};
  Index rgb_{"rgb.txt", "# stamp path\n", "", nullptr};
  std::vector<StampedPose> groundtruth_;
  bool any_amplitude_ = false;
};

}  // namespace tofslam
