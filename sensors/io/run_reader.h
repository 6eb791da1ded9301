// Reads a run directory (datasets/README.md): validates every index file up front, then streams
// events in time order; images are loaded only when asked for. A TUM RGB-D sequence folder (no
// run.yaml) is read as a run with Kinect default intrinsics (or those given in the options).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "sensors/calibration.h"
#include "sensors/encoder_ticks.h"
#include "sensors/io/tum_io.h"
#include "sensors/landmark_map.h"
#include "sensors/measurements.h"

namespace tofslam {

struct RunOpenOptions {
  // For folders without run.yaml (TUM RGB-D): intrinsics and depth scale to use.
  std::optional<CameraIntrinsics> intrinsics;
  double tum_depth_scale_per_m = 5000.0;
  // Check that every listed image exists (cheap stat per file).
  bool check_images_exist = true;
};

// One entry of depth.txt / amplitude.txt / rgb.txt.
struct ImageEntry {
  double stamp = 0.0;
  std::string path;  // absolute or relative to the working directory
  std::string list_file;
  int line = 0;
};

// The order is the tie-break at equal stamps (odometry before the depth frame it reaches).
enum class EventType { kEncoder, kOdometryPose, kDepth, kColor };

// A time-ordered event; `index` points into encoders(), odometry_poses(), depth() or rgb().
struct RunEvent {
  EventType type = EventType::kEncoder;
  double stamp = 0.0;
  size_t index = 0;
};

class RunReader {
 public:
  // Throws InputError ("file:line: what is wrong") for any invalid part of the run.
  static RunReader Open(const std::string& dir, const RunOpenOptions& options = {});

  const std::string& dir() const { return dir_; }
  const RunConfig& config() const { return config_; }
  bool has_run_yaml() const { return has_run_yaml_; }
  const std::optional<LandmarkMap>& landmarks() const { return landmarks_; }
  // Unwrapped (wheels.counter_bits), without the samples rejected as impossible tick jumps.
  const std::vector<EncoderSample>& encoders() const { return encoders_; }
  const EncoderTickStats& encoder_ticks() const { return encoder_ticks_; }
  // odometry_increments.txt composed into poses of the base in the odometry frame (an odometry
  // that reports motion, such as nav_msgs/Odometry, instead of ticks).
  const std::vector<OdometryPoseSample>& odometry_poses() const { return odometry_poses_; }
  const std::vector<ImageEntry>& depth() const { return depth_; }
  const std::vector<ImageEntry>& amplitude() const { return amplitude_; }
  const std::vector<ImageEntry>& rgb() const { return rgb_; }
  const std::vector<StampedPose>& groundtruth() const { return groundtruth_; }

  // All events merged by stamp (encoders first at equal stamps, then depth, then colour).
  const std::vector<RunEvent>& events() const { return events_; }
  double StartStamp() const;
  double EndStamp() const;

  // Lazy loaders; they validate the image (InputError naming the image and its list line).
  DepthFrame LoadDepthFrame(size_t index) const;
  ColorImage LoadColor(size_t index) const;

 private:
  // The steps of Open: the image lists (amplitude checked against depth), the wheel streams, and
  // every stream merged into one time-ordered event list.
  void ReadImageStreams(const RunOpenOptions& options);
  void ReadOdometryStreams();
  void MergeEvents();

  std::string dir_;
  RunConfig config_;
  bool has_run_yaml_ = false;
  std::optional<LandmarkMap> landmarks_;
  std::vector<EncoderSample> encoders_;
  EncoderTickStats encoder_ticks_;
  std::vector<OdometryPoseSample> odometry_poses_;
  std::vector<ImageEntry> depth_, amplitude_, rgb_;
  std::vector<StampedPose> groundtruth_;
  std::vector<RunEvent> events_;
};

// The ground-truth camera pose T_world_cam at stamp t: interpolated between the neighbouring
// ground-truth poses (the nearest end outside them); ground truth of the base is carried to the
// camera by run.yaml's T_base_cam. nullopt when the run has no ground truth.
std::optional<Eigen::Isometry3d> GroundTruthCameraAt(const RunReader& run, double t);

}  // namespace tofslam
