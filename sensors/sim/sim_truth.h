// truth.yaml: what the simulator knows and a user would not, so calibration and estimation can be
// scored. run.yaml holds the nominal calibration; truth.yaml the true one:
//   scenario, seed
//   wheels: {model, ticks_per_revolution, left_wheel_radius_m, right_wheel_radius_m,
//            track_width_m, wheelbase_m, steering_bias_rad, slip_noise_m_per_sqrt_m}
//   T_base_cam, T_cam_rgb: {translation_m, quaternion_xyzw}   (true mounts)
//   chessboard: {inner_cols, inner_rows, square_m}             (chessboard scenario only)
//   tags: [{id, rendered_id, size_m, T_world_tag, T_world_tag_mapped}]
//         T_world_tag is where the tag really is, T_world_tag_mapped what landmarks.yaml says
//         (they differ under survey noise or a moved-landmark fault); rendered_id != id marks a
//         mis-identified tag. Tag frame: see sensors/sim/scene.h (z into the tag).
//   faults: {slip_bursts: [{start_s, duration_s, fraction, left, right}],
//            depth_gaps: [{start_s, duration_s}],
//            kidnaps: [{start_s, duration_s, distance_m}]}
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "sensors/calibration.h"
#include "sensors/sim/scenario.h"

namespace tofslam::sim {

struct TagTruth {
  int id = 0;
  int rendered_id = 0;
  double size_m = 0.16;
  Eigen::Isometry3d T_world_tag = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_world_tag_mapped = Eigen::Isometry3d::Identity();
};

struct SimTruth {
  std::string scenario;
  int seed = 0;
  WheelParameters wheels;  // true values
  double steering_bias_rad = 0.0;
  double slip_noise_m_per_sqrt_m = 0.0;
  Eigen::Isometry3d T_base_cam = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_cam_rgb = Eigen::Isometry3d::Identity();
  bool has_chessboard = false;
  int chessboard_inner_cols = 0;
  int chessboard_inner_rows = 0;
  double chessboard_square_m = 0.0;
  std::vector<TagTruth> tags;
  std::vector<SlipBurst> slip_bursts;
  std::vector<DepthGap> depth_gaps;
  std::vector<Kidnap> kidnaps;
};

// Throws InputError naming file, line and key.
SimTruth LoadSimTruth(const std::string& path);
std::string SimTruthToYaml(const SimTruth& truth);
void SaveSimTruth(const std::string& path, const SimTruth& truth);  // atomic

}  // namespace tofslam::sim
