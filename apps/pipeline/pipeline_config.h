// Configuration of the whole pipeline: plain structs with defaults in code; `--config FILE`
// (YAML) overrides any of them, and an unknown key is an error naming file and line. The
// defaults are what every app uses; report.json prints the configuration a run used.
#pragma once

#include <cmath>
#include <string>

#include "backend/estimator.h"
#include "frontend/depth_to_cloud.h"
#include "frontend/icp_registration.h"
#include "frontend/landmark_observer.h"
#include "frontend/odometry_consistency.h"
#include "frontend/wheel_odometry.h"
#include "map/color_voxel_map.h"

namespace tofslam::pipeline {

// When a depth frame becomes a keyframe (measured against the last keyframe).
struct KeyframePolicy {
  double min_translation_m = 0.20;
  double min_rotation_deg = 10.0;
  double max_interval_s = 1.0;
  std::string Validate() const;
};

// Tag detection in the pipeline: quad detection on a 2x decimated image (edges are refined at
// full resolution), about 4x faster than full resolution on 640x480 at equal corner accuracy.
inline frontend::TagDetectorConfig DefaultTagConfig() {
  frontend::TagDetectorConfig c;
  c.decimate = 2.0;
  return c;
}

struct PipelineConfig {
  std::string mode = "window";  // window | kf | odometry | icp
  KeyframePolicy keyframes;
  bool use_odometry = true;   // wheel encoders, when the run has them
  bool use_icp = true;        // ICP between keyframes
  bool use_landmarks = true;  // AprilTag observations
  // Wheel odometry covariance: besides the random walks of run.yaml (noise_fraction,
  // steering_noise_rad), the residual calibration uncertainty of a robot measured by hand: a
  // steering zero known to 0.3 deg, wheel radii to 2 % (common) and 0.5 % (right vs left).
  frontend::WheelOdometryConfig wheel_odometry = [] {
    frontend::WheelOdometryConfig w;
    w.steering_offset_sigma_rad = 0.3 * M_PI / 180.0;
    w.scale_sigma = 0.02;
    w.differential_scale_sigma = 0.005;
    return w;
  }();
  // ICP input: decimate large depth images to at most this width (64x48 PMD frames stay as is).
  int icp_max_width_px = 160;
  frontend::DepthToCloudConfig icp_cloud;
  frontend::IcpConfig icp;
  // ICP results whose inlier fraction is below this are dropped (counted as rejections).
  double icp_min_inlier_fraction = 0.3;
  // ICP information is the Hessian over the residual variance, which assumes independent
  // residuals; neighbouring ToF pixels are correlated and part of the error is systematic (depth
  // bias, calibration), repeated at every keyframe rather than averaging out, so it is scaled
  // down by this factor. Measured on the simulated corridor (slam_offline reports): ICP alone
  // drifts 0.23 deg/m (RPE of --mode icp); with 0.25 the window's landmark gate still rejected
  // correct tags after a long tag-less stretch (seed 2: 0.130 m ATE), with 0.1 it does not
  // (0.027 m), and on the other seeds the ATE is unchanged (within 1 mm).
  double icp_information_scale = 0.1;
  // The ICP motion reaches the base through T_base_cam: an extrinsic rotation error of
  // landmark_extrinsic_sigma_rad tilts a translation t by |t| * sigma (a 0.3 deg error makes a
  // 20 cm step 1 mm off sideways, far more than ICP's own millimetre-level precision), so that
  // term is added to the ICP covariance in the base frame, on top of these floors.
  double icp_min_sigma_m = 0.001;
  double icp_min_sigma_rad = 0.0005;
  // Largest disagreement accepted between ICP and the odometry guess (beyond: ICP rejected).
  double icp_max_deviation_m = 0.25;
  double icp_max_deviation_deg = 10.0;
  // Wheel-slip / odometry-outlier detection against ICP (frontend/odometry_consistency.h): the
  // odometry of a keyframe that disagrees with ICP where ICP observes well loses its information
  // there (counted as "odometry_inconsistent_with_icp"); an encoder dropout drops it
  // ("odometry_encoder_gap"). Every estimator mode gets the same, checked measurements.
  frontend::OdometryConsistencyConfig odometry_consistency;
  frontend::TagDetectorConfig tags = DefaultTagConfig();
  // "predicted": detect tags only in keyframes where a known tag is predicted in view of a
  // camera, plus a blind detection every tag_blind_interval_s for tags not in the map;
  // "always": in every keyframe.
  std::string tag_detection = "predicted";
  double tag_blind_interval_s = 2.0;
  double tag_view_margin = 0.3;   // fraction of the image size added around it
  double tag_max_range_m = 6.0;
  frontend::LandmarkObserverConfig landmark_observer;
  // Uncertainty of the robot-camera calibration T_base_cam, added to every tag observation's
  // covariance: a landmark factor measures the tag through T_base_cam, so a 0.3 deg calibration
  // error is a 0.3 deg observation error however sharp the tag looks (section 2 calibration
  // targets 0.3 deg). Rotation adds d * sigma_rad of lever arm at tag distance d.
  double landmark_extrinsic_sigma_rad = 0.006;
  double landmark_extrinsic_sigma_m = 0.005;
  // Map input (coloured): decimate large depth images to at most this width.
  bool build_map = true;
  bool colorize = true;
  int map_max_width_px = 160;
  map::VoxelMapConfig map;
  backend::EstimatorOptions estimator;  // T_base_cam and landmarks come from the run
  // Use the run's first ground-truth pose as the start pose (the paper's robot starts at a
  // known position; the world frame is that of landmarks.yaml). Off: identity / first tag fix.
  bool initial_pose_from_groundtruth = true;
  // Re-optimize every keyframe in one batch at the end and build the map from those poses.
  bool final_batch = false;

  std::string Validate() const;
};

// Reads a YAML file onto `config` (keys: mode, keyframes, use_*, icp_*, tags, map, ...).
// Throws InputError naming the file, the line and the key.
void LoadPipelineConfig(const std::string& path, PipelineConfig* config);

}  // namespace tofslam::pipeline
