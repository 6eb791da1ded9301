// The one pipeline every app runs (DESIGN.md data flow):
//   source events -> frontend (wheel odometry, depth cloud, ICP against the last keyframe,
//   AprilTags, colouring) -> one KeyframeMeasurements per keyframe -> estimator (window | kf |
//   odometry | icp) -> finalized keyframes -> coloured voxel map.
// Events must arrive in stamp order per stream; a depth frame is processed once the encoder
// stream has passed its stamp (so odometry is interpolated, never extrapolated), or at once when
// the run has no encoders.
#pragma once

#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "apps/pipeline/frontend_pose_tracker.h"
#include "apps/pipeline/pipeline_config.h"
#include "apps/pipeline/stage_timer.h"
#include "backend/estimator.h"
#include "frontend/depth_to_cloud.h"
#include "frontend/icp_registration.h"
#include "frontend/landmark_observer.h"
#include "frontend/odometry_consistency.h"
#include "frontend/wheel_odometry.h"
#include "map/color_voxel_map.h"
#include "sensors/calibration.h"
#include "sensors/landmark_map.h"
#include "sensors/measurements.h"
#include "sensors/tum_io.h"

namespace tofslam::pipeline {

// Counters of what the frontend did, with reasons, for report.json.
struct FrontendCounters {
  int64_t depth_frames = 0;
  int64_t keyframes = 0;
  int64_t icp_runs = 0;
  int64_t icp_converged = 0;
  std::map<std::string, int64_t> rejections;  // reason -> count
  int64_t colored_points = 0;
  int64_t map_insertions = 0;
};

class SlamPipeline {
 public:
  // Throws std::invalid_argument when the configuration is invalid.
  SlamPipeline(const RunConfig& run, const std::optional<LandmarkMap>& landmarks,
               const PipelineConfig& config);
  ~SlamPipeline();

  void OnEncoder(const EncoderSample& sample);
  void OnDepth(DepthFrame frame);
  void OnColor(ColorImage image);
  // A colour image that is decoded only if a keyframe uses it (offline runs: most are not).
  void OnColorLazy(double stamp, std::function<ColorImage()> load);
  // Processes what is pending, finalizes every keyframe and inserts the rest into the map.
  void Finish();
  // --final-batch: replaces keyframe poses by a batch solution (after Finish()) and builds the
  // map from them (with config.final_batch, clouds are kept until then instead of inserted).
  void ReplaceKeyframePoses(const std::map<int64_t, Eigen::Isometry3d>& T_world_base);

  // Called with (stamp, T_world_gtframe) each time a depth frame has been processed (live output).
  std::function<void(double, const Eigen::Isometry3d&)> on_pose;

  // One pose per processed depth frame, of the frame groundtruth.txt describes (base for our
  // runs, camera for TUM / 7-Scenes), from the final keyframe poses. Valid after Finish().
  std::vector<StampedPose> FrameTrajectory() const;
  std::vector<StampedPose> KeyframeTrajectory() const;  // T_world_gtframe of every keyframe
  const map::ColorVoxelMap* voxel_map() const { return map_.get(); }
  const backend::Estimator& estimator() const { return *estimator_; }
  const StageTimes& times() const { return times_; }
  const FrontendCounters& counters() const { return counters_; }
  // Landmark observer counts (detections, accepted, rejections by reason) for report.json.
  nlohmann::json landmark_report() const;
  int icp_decimation() const { return config_.icp_cloud.decimation; }
  // Sends finalized keyframes' coloured clouds (camera frame) with T_world_cam to `sink` instead
  // of the pipeline's own map (slam_live's mapping thread). Call before the first event.
  using MapSink = std::function<void(int64_t keyframe_id, PointCloud cloud_cam,
                                     const Eigen::Isometry3d& T_world_cam)>;
  void SetMapSink(MapSink sink);
  const PipelineConfig& config() const { return config_; }
  // What the estimator was created with (T_base_cam, landmarks, initial pose, window/kf configs).
  const backend::EstimatorOptions& estimator_options() const { return estimator_options_; }
  const RunConfig& run_config() const { return run_; }
  // Measurements handed to the estimator (for the final batch and for reports).
  const std::vector<KeyframeMeasurements>& measurements() const { return measurements_; }

 private:
  struct Keyframe {
    int64_t id = 0;
    double stamp = 0.0;
    PointCloud icp_cloud;  // the keyframe's cloud (landmark refinement)
    std::shared_ptr<frontend::IcpTarget> target;  // prepared once, target of the next ICPs
    PointCloud map_cloud;  // coloured, for the map (cleared once inserted)
  };
  struct FrameRecord {
    double stamp = 0.0;
    int64_t keyframe_id = 0;
    Eigen::Isometry3d T_kf_frame = Eigen::Isometry3d::Identity();  // base frames
  };

  void ProcessReadyFrames(bool flush);
  void ProcessDepth(const DepthFrame& frame);
  // Slip detection (frontend/odometry_consistency.h): the keyframe's odometry information after
  // comparing it with ICP's, counting a detection in the rejections.
  Matrix6d CheckedOdometryInformation(const frontend::WheelOdometry::Result& odo,
                                      const KeyframeMeasurements& m);
  void InsertFinalized();
  const ColorImage* NearestColor(double stamp);
  // Whether a known tag may be in view of either camera at T_world_cam (predicted by the
  // frontend's tracker, independent of the estimator), or the blind-detection interval has passed (for tags not in the map).
  bool TagDetectionWorthwhile(double stamp, const Eigen::Isometry3d& T_world_cam);
  Eigen::Isometry3d GtFrameOffset() const;  // T_base_gtframe

  RunConfig run_;
  PipelineConfig config_;
  Eigen::Isometry3d T_base_cam_, T_cam_base_;
  std::unique_ptr<frontend::WheelOdometry> wheels_;
  std::unique_ptr<frontend::EncoderGapMonitor> encoder_gaps_;  // odometry across a dropout is void
  std::unique_ptr<frontend::IcpRegistration> icp_;
  std::unique_ptr<frontend::LandmarkObserver> observer_;
  backend::EstimatorOptions estimator_options_;
  std::unique_ptr<backend::Estimator> estimator_;
  std::unique_ptr<FrontendPoseTracker> tracker_;  // for the tag-visibility test only
  CameraIntrinsics icp_grid_intrinsics_;
  std::unique_ptr<map::ColorVoxelMap> map_;
  MapSink map_sink_;
  bool map_clouds_ = false;  // compute coloured map clouds (own map or sink)

  std::deque<DepthFrame> pending_depth_;
  struct PendingColor {
    double stamp = 0.0;
    std::function<ColorImage()> load;  // empty once loaded
    std::shared_ptr<ColorImage> image;
  };
  std::deque<PendingColor> colors_;
  LandmarkMap landmarks_;
  double last_blind_tag_detection_ = -1e300;
  double last_encoder_stamp_ = -1e300;
  bool encoder_gap_counted_ = false;  // one count per dropout, not per frame

  std::optional<Keyframe> last_keyframe_;
  std::map<int64_t, Keyframe> unfinalized_;  // waiting for the estimator to finalize them
  std::vector<FrameRecord> frames_;
  std::vector<KeyframeMeasurements> measurements_;
  std::map<int64_t, Eigen::Isometry3d> final_poses_;  // T_world_base of finalized keyframes
  std::map<int64_t, double> keyframe_stamps_;
  std::map<int64_t, PointCloud> batch_clouds_;  // map clouds kept for --final-batch
  Eigen::Isometry3d T_kflast_prev_frame_ = Eigen::Isometry3d::Identity();  // for the motion model
  double prev_frame_stamp_ = 0.0;
  Eigen::Isometry3d velocity_step_ = Eigen::Isometry3d::Identity();  // last frame-to-frame motion
  double velocity_dt_ = 0.0;
  int64_t next_keyframe_id_ = 0;

  StageTimes times_;
  FrontendCounters counters_;
};

}  // namespace tofslam::pipeline
