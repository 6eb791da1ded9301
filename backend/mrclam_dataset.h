// The UTIAS MR.CLAM dataset (Leung et al., IJRR 2011) as keyframe measurements for the estimators:
// odometry commands (v, ω) integrated between keyframes with a propagated covariance, and
// range-bearing sightings of the known landmarks (barcodes mapped to subjects; sightings of other
// robots are skipped). Used by mrclam_benchmark, the real-data fusion benchmark.
#pragma once

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "sensors/measurements.h"

namespace tofslam::backend {

struct MrclamData {
  struct Odometry {
    double stamp, v_mps, omega_radps;
  };
  struct Sighting {
    double stamp;
    int subject;
    double range_m, bearing_rad;
  };
  struct Truth {
    double stamp;
    Eigen::Vector3d xy_yaw;
  };
  std::vector<Odometry> odometry;
  std::vector<Sighting> sightings;  // landmark subjects only
  std::vector<Truth> groundtruth;
  std::map<int, Eigen::Vector2d> landmarks;  // subject -> position
  int skipped_sightings = 0;                 // other robots or unknown barcodes
};

// Reads Robot{N}_Odometry.dat, Robot{N}_Measurement.dat, Robot{N}_Groundtruth.dat,
// Landmark_Groundtruth.dat and Barcodes.dat; throws InputError (file:line) on malformed rows.
MrclamData LoadMrclam(const std::string& dir, int robot);

struct MrclamNoise {
  // Odometry: per step, sigma² = (alpha * |motion|)² + (rate * sqrt(dt))²; body x, y, yaw.
  double alpha_forward = 0.15;     // m per m
  double alpha_lateral = 0.03;     // m per m
  double alpha_turn = 0.10;        // rad per rad
  double alpha_turn_per_m = 0.05;  // rad per m
  double rate_m = 0.005;           // m / sqrt(s)
  double rate_rad = 0.02;          // rad / sqrt(s)
  double sigma_range_m = 0.2;
  double sigma_bearing_rad = 0.08;
  double max_keyframe_interval_s =
      1.0;  // a keyframe at each sighting stamp and at least this often
};

// Keyframes over the ground-truth span: keyframe ids 0.., stamps, odometry (T_prev_curr with 6x6
// information; z, roll and pitch held tight), range-bearing sightings at that stamp.
std::vector<KeyframeMeasurements> MrclamKeyframes(const MrclamData& data, const MrclamNoise& noise);

// Ground truth (x, y, yaw) at a stamp, linearly interpolated (yaw on the circle); false outside.
bool MrclamTruthAt(const MrclamData& data, double stamp, Eigen::Vector3d* xy_yaw);

}  // namespace tofslam::backend
