// Writes a run directory (datasets/README.md). Images go to depth/, amplitude/, rgb/ as soon as
// they are added (each atomically); the index files and YAML are written by Close(), each to a
// temporary name first, so an interrupted writer leaves no half-written index.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "sensors/calibration.h"
#include "sensors/landmark_map.h"
#include "sensors/measurements.h"
#include "sensors/tum_io.h"

namespace tofslam {

class RunWriter {
 public:
  // Creates dir (and its image folders). Throws std::runtime_error when it cannot.
  RunWriter(const std::string& dir, const RunConfig& config);

  void SetLandmarks(const LandmarkMap& map) { landmarks_ = map; }
  void AddEncoder(const EncoderSample& sample);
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
  std::string odometry_, depth_, amplitude_, rgb_;
  std::vector<StampedPose> groundtruth_;
  bool any_amplitude_ = false;
};

}  // namespace tofslam
