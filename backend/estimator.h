// The estimator interface shared by every fusion mode (sliding window, Kalman filter, dead
// reckoning). The pipeline feeds one KeyframeMeasurements per keyframe in stamp order, reads the
// current poses, and takes finalized keyframes (poses that will not change any more) for mapping.
// No Ceres and no OpenCV here.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <initializer_list>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "backend/estimator_config.h"
#include "sensors/landmark_map.h"
#include "sensors/measurements.h"

namespace tofslam::backend {

struct FinalizedKeyframe {
  int64_t keyframe_id = 0;
  double stamp = 0.0;
  Eigen::Isometry3d T_world_base = Eigen::Isometry3d::Identity();
};

struct EstimatorStats {
  std::map<std::string, int64_t>
      factors;  // "odometry", "icp", "landmark", "range_bearing", "planar", "prior"
  std::map<std::string, int64_t>
      rejections;                // reason -> count ("landmark_chi2", "landmark_unknown_id", ...)
  std::vector<double> solve_ms;  // one per AddKeyframe
  // Estimated odometry calibration offsets (steering zero, wheel-radius scale, right/left ratio),
  // in units of their prior sigmas (sensors/measurements.h); empty when not estimated.
  std::vector<double> odometry_calibration;
};

// A relocalization's verdict on the odometry (backend/relocalization.h): the estimate agreed with
// the landmarks at keyframe `after_keyframe` and already disagreed beyond its covariance at
// `through_keyframe`, so a fault the frontend could not see (a slip along a wall, where ICP is
// blind) lies in the relative motion between them. after_keyframe is -1 when no landmark had
// agreed before.
struct OdometryFault {
  int64_t after_keyframe = -1;
  int64_t through_keyframe = 0;
};

class Estimator {
 public:
  virtual ~Estimator() = default;
  virtual std::string Name() const = 0;                         // "window", "kf", "odometry", "icp"
  virtual void AddKeyframe(const KeyframeMeasurements& m) = 0;  // in stamp order
  virtual Eigen::Isometry3d LatestPose() const = 0;  // T_world_base of the newest keyframe
  virtual std::map<int64_t, Eigen::Isometry3d> Poses()
      const = 0;  // every keyframe, finalized included
  virtual std::vector<FinalizedKeyframe>
  TakeFinalized() = 0;        // newly final keyframes since the last call
  virtual void Finish() = 0;  // finalize everything left
  virtual EstimatorStats Stats() const = 0;
  // Odometry faults found by relocalizations since the last call (none by default).
  virtual std::vector<OdometryFault> TakeOdometryFaults() { return {}; }
  // A loop closure moved the map: re-express the state that is still open (not finalized) in the
  // corrected world frame, x_new = T_new_old * x_old (a rigid correction; the window moves its
  // marginalization prior with it). Returns false when the estimator cannot (default).
  virtual bool ApplyCorrection(const Eigen::Isometry3d& T_worldnew_worldold) {
    (void)T_worldnew_worldold;
    return false;
  }
};

struct EstimatorOptions {
  Eigen::Isometry3d T_base_cam =
      Eigen::Isometry3d::Identity();  // landmark observations are T_cam_tag
  LandmarkMap landmarks;              // known tags, may be empty
  std::map<int, Eigen::Vector2d>
      point_landmarks;  // known point landmarks (range-bearing), may be empty
  // Else: identity, or the first landmark fix when a known tag is seen in the first keyframe.
  bool has_initial_pose = false;
  Eigen::Isometry3d T_world_base_initial = Eigen::Isometry3d::Identity();
  WindowConfig window;
  KalmanConfig kf;
};

// The fusion modes and their names (command line, YAML `mode:`, report.json).
enum class EstimatorMode { kWindow, kKf, kOdometry, kIcp };
inline constexpr std::initializer_list<std::pair<const char*, EstimatorMode>> kEstimatorModeNames =
    {{"window", EstimatorMode::kWindow},
     {"kf", EstimatorMode::kKf},
     {"odometry", EstimatorMode::kOdometry},
     {"icp", EstimatorMode::kIcp}};
std::string EstimatorModeName(EstimatorMode mode);
// Throws std::invalid_argument naming the accepted names.
EstimatorMode ParseEstimatorMode(const std::string& name);
std::vector<std::string> EstimatorModes();  // the names, in the order above

// Throws std::invalid_argument on an invalid configuration.
std::unique_ptr<Estimator> CreateEstimator(EstimatorMode mode, const EstimatorOptions& options);
// By name (tests, the benchmark tools' mode lists); an unknown name throws too.
inline std::unique_ptr<Estimator> CreateEstimator(const std::string& mode,
                                                  const EstimatorOptions& options) {
  return CreateEstimator(ParseEstimatorMode(mode), options);
}

}  // namespace tofslam::backend
