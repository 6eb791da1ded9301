// A simulation scenario (datasets/scenarios/*.yaml): the world, the path, the robot (nominal and
// true wheel parameters), the cameras and their mounts (nominal and true), the survey quality of
// the landmark map and the faults. Keys are strict (sensors/yaml_fields.h): an unknown key is an
// error naming file, line and key. See datasets/scenarios/README.md for the key list.
#pragma once

#include <string>
#include <vector>

#include "sensors/calibration.h"
#include "sensors/sim/color_renderer.h"
#include "sensors/sim/scene.h"
#include "sensors/sim/tof_renderer.h"
#include "sensors/sim/trajectory.h"
#include "sensors/sim/wheel_sim.h"

namespace tofslam {
class YamlObject;  // sensors/yaml_fields.h
}

namespace tofslam::sim {

struct DepthGap {
  double start_s = 0.0;
  double duration_s = 0.0;
};
// The world has tag `id` moved by offset_m (world frame); landmarks.yaml keeps the old pose.
struct MovedLandmark {
  int id = 0;
  Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();
};
// Tag `id` (as listed in landmarks.yaml) is printed with `rendered_id`.
struct MisidentifiedTag {
  int id = 0;
  int rendered_id = 0;
};

struct Faults {
  std::vector<SlipBurst> slip_bursts;
  std::vector<DepthGap> depth_gaps;
  std::vector<MovedLandmark> moved_landmarks;
  std::vector<MisidentifiedTag> misidentified_tags;
  std::vector<Kidnap> kidnaps;  // sensors/sim/kidnap.h
  bool InDepthGap(double t) const;
};

struct Scenario {
  std::string name = "scenario";
  std::string file;
  double duration_s = 0.0;  // 0: the path's duration
  Scene scene;              // static quads, movers, tag placements (tag quads come later)
  PathConfig path;
  WheelParameters wheels_nominal;  // run.yaml
  WheelSimConfig wheels;           // truth + noise
  TofParameters tof;
  TofSimConfig tof_sim;
  bool has_rgb = true;
  ColorCameraParameters rgb;
  ColorSimConfig rgb_sim;
  Eigen::Isometry3d T_base_cam = Eigen::Isometry3d::Identity();  // true
  Eigen::Isometry3d T_base_cam_nominal = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_cam_rgb = Eigen::Isometry3d::Identity();  // true
  Eigen::Isometry3d T_cam_rgb_nominal = Eigen::Isometry3d::Identity();
  double survey_noise_m = 0.0;  // landmarks.yaml perturbation (imperfect survey), per axis
  double survey_noise_deg = 0.0;
  Faults faults;
};

// Reads and validates a scenario file. Throws InputError("file:line: key: what is wrong").
Scenario LoadScenario(const std::string& path);

// The `slip_bursts` and `depth_gaps` lists of a `faults` block (scenario files and truth.yaml).
std::vector<SlipBurst> ReadSlipBursts(YamlObject& faults);
std::vector<DepthGap> ReadDepthGaps(YamlObject& faults);
std::vector<Kidnap> ReadKidnaps(
    YamlObject& faults);  // `kidnaps: [{start_s, duration_s, distance_m}]`

// Resolves --scenario: an existing path is used as is, otherwise NAME is looked up as
// NAME.yaml in the bundled datasets/scenarios folder. Empty when not found.
std::string ResolveScenarioPath(const std::string& name_or_path);
std::string BundledScenarioDir();

// Camera intrinsics of a square-pixel pinhole with the principal point in the image centre.
CameraIntrinsics IntrinsicsFromFov(int width_px, int height_px, double hfov_rad);

// Roll-pitch-yaw (radians, R = Rz(yaw) Ry(pitch) Rx(roll)) and translation to a pose.
Eigen::Isometry3d PoseFromXyzRpy(const Eigen::Vector3d& xyz_m, const Eigen::Vector3d& rpy_rad);
// A camera mount on the base: optical axis towards base direction look_yaw (0 forward, +90 left),
// tilted down by pitch_down, rolled about the optical axis by roll.
Eigen::Isometry3d CameraMount(const Eigen::Vector3d& xyz_m, double look_yaw_rad,
                              double pitch_down_rad, double roll_rad);

}  // namespace tofslam::sim
