// The one pipeline every app runs (DESIGN.md data flow). It only routes events:
//   source events -> frontend::KeyframeFrontend -> one KeyframeMeasurements per keyframe ->
//   estimator (window | kf | odometry | icp) -> finalized keyframes -> coloured voxel map.
// Events must arrive in stamp order per stream; a depth frame is handed to the frontend once the
// encoder stream has passed its stamp (so odometry is interpolated, never extrapolated), or at
// once when the run has no encoders.
#pragma once

#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "apps/pipeline/loop_closing.h"
#include "apps/pipeline/pipeline_config.h"
#include "apps/pipeline/serial_worker.h"
#include "backend/estimator.h"
#include "frontend/compact_cloud.h"
#include "frontend/keyframe_frontend.h"
#include "map/color_voxel_map.h"
#include "sensors/calibration.h"
#include "sensors/io/tum_io.h"
#include "sensors/landmark_map.h"
#include "sensors/measurements.h"
#include "sensors/stage_timer.h"

namespace tofslam::pipeline {

class SlamPipeline {
 public:
  // Throws std::invalid_argument when the configuration is invalid.
  SlamPipeline(const RunConfig& run, const std::optional<LandmarkMap>& landmarks,
               const PipelineConfig& config);
  ~SlamPipeline();

  void OnEncoder(const EncoderSample& sample);
  void OnOdometryPose(const OdometryPoseSample& sample);
  // prepared: the frame's PrepareFrame computed ahead (DepthPrefetcher).
  void OnDepth(DepthFrame frame, std::optional<frontend::PreparedFrame> prepared = {});
  // The frontend's per-frame work that depends on the frame alone; const and thread-safe.
  frontend::PreparedFrame PrepareFrame(const DepthFrame& frame, StageTimes* times) const;
  void OnColor(ColorImage image);
  // A colour image that is decoded only if a keyframe uses it (offline runs: most are not).
  void OnColorLazy(double stamp, std::function<ColorImage()> load);
  // slam_offline --threads 2: keyframes are completed (colour, tags, map cloud) on one thread
  // and then go to the estimator, loop closing and map bookkeeping on another, each in keyframe
  // order, while the frontend goes on tracking. Tracking reads neither, so the results are those
  // of one thread. Call before the first event; not with on_pose or a map sink (they read the
  // estimator from the caller's thread).
  void RunKeyframesOnThreads();
  // Processes what is pending, finalizes every keyframe and inserts the rest into the map.
  void Finish();
  // --final-batch without loop closing: replaces keyframe poses by a batch solution (after
  // Finish()) and builds the map from them (with config.final_batch, clouds are kept until then
  // instead of inserted). With loop closing, Finish() solves the global graph as the batch.
  void ReplaceKeyframePoses(const std::map<int64_t, Eigen::Isometry3d>& T_world_base);

  // Called with (stamp, T_world_gtframe) each time a depth frame has been processed (live output).
  std::function<void(double, const Eigen::Isometry3d&)> on_pose;

  // One pose per processed depth frame, of the frame groundtruth.txt describes (base for our
  // runs, camera for TUM / 7-Scenes), from the final keyframe poses. Valid after Finish().
  std::vector<StampedPose> FrameTrajectory() const;
  std::vector<StampedPose> KeyframeTrajectory() const;  // T_world_gtframe of every keyframe
  const map::ColorVoxelMap* voxel_map() const { return map_.get(); }
  const backend::Estimator& estimator() const { return *estimator_; }
  // Stage timings of the frontend and of the pipeline's own stages (estimator, map insertion).
  StageTimes times() const;
  const frontend::FrontendCounters& counters() const { return frontend_->counters(); }
  std::vector<double> FrontendOdometryCalibration() const {
    return frontend_->OdometryCalibration();
  }
  int64_t map_insertions() const { return map_insertions_; }
  // The keyframe map clouds kept for the map built at the end: the most at once, and their bytes.
  size_t peak_stored_clouds() const { return peak_batch_clouds_; }
  size_t peak_stored_cloud_bytes() const { return peak_batch_cloud_bytes_; }
  // Landmark observer counts (detections, accepted, rejections by reason) for report.json.
  nlohmann::json landmark_report() const;
  int icp_decimation() const { return frontend_->icp_decimation(); }
  // Sends finalized keyframes' coloured clouds (camera frame) with T_world_cam to `sink` instead
  // of the pipeline's own map (slam_live's mapping thread). Call before the first event.
  using MapSink = std::function<void(int64_t keyframe_id, PointCloud cloud_cam,
                                     const Eigen::Isometry3d& T_world_cam)>;
  void SetMapSink(MapSink sink);
  // With a map sink: called with every stored keyframe's corrected T_world_cam after the loop
  // closing moved the poses (and at the end), so that the sink's map is rebuilt.
  using MapPosesSink = std::function<void(std::map<int64_t, Eigen::Isometry3d> T_world_cam)>;
  void SetMapPosesSink(MapPosesSink sink) { map_poses_sink_ = std::move(sink); }
  // The rays of the keyframes' map clouds (frontend::CompactCloud).
  std::shared_ptr<const frontend::CompactCloud::Rays> MapCloudRays();
  const PipelineConfig& config() const { return config_; }
  // What the estimator was created with (T_base_cam, landmarks, initial pose, window/kf configs).
  const backend::EstimatorOptions& estimator_options() const { return estimator_options_; }
  const RunConfig& run_config() const { return run_; }
  // Measurements handed to the estimator (for the final batch and for reports).
  const std::vector<KeyframeMeasurements>& measurements() const { return measurements_; }
  // Loop closing (window mode with loop_closure.enabled), else nullptr.
  const LoopClosing* loop_closing() const { return loop_.get(); }
  Eigen::Isometry3d T_base_gtframe() const { return GtFrameOffset(); }

 private:
  struct FrameRecord {
    double stamp = 0.0;
    int64_t keyframe_id = 0;
    Eigen::Isometry3d T_kf_frame = Eigen::Isometry3d::Identity();  // base frames
  };

  void ProcessReadyFrames(bool flush);
  void ProcessDepth(const DepthFrame& frame, std::optional<frontend::PreparedFrame> prepared);
  void AddKeyframe(frontend::FrameResult result);
  void InsertFinalized();
  // Map clouds are kept and inserted at the end (final batch, or loop closing, which may move
  // every keyframe) instead of as keyframes are finalized.
  bool DeferMap() const { return config_.final_batch || (loop_ && !map_sink_); }
  void InsertDeferredClouds();
  void StoreCloud(int64_t keyframe_id, const PointCloud& cloud);  // compact, until the end
  Eigen::Isometry3d GtFrameOffset() const;                        // T_base_gtframe

  RunConfig run_;
  PipelineConfig config_;
  Eigen::Isometry3d T_base_cam_;
  std::unique_ptr<frontend::KeyframeFrontend> frontend_;
  backend::EstimatorOptions estimator_options_;
  std::unique_ptr<backend::Estimator> estimator_;
  std::unique_ptr<LoopClosing> loop_;
  std::unique_ptr<map::ColorVoxelMap> map_;
  MapSink map_sink_;
  MapPosesSink map_poses_sink_;
  void SendCorrectedPoses();  // to map_poses_sink_

  struct PendingDepth {
    DepthFrame frame;
    std::optional<frontend::PreparedFrame> prepared;  // none: the frontend computes it
  };
  std::deque<PendingDepth> pending_depth_;  // waiting for the encoders to pass their stamps
  std::map<int64_t, PointCloud> unfinalized_clouds_;  // map clouds waiting for final poses
  std::vector<FrameRecord> frames_;
  std::vector<KeyframeMeasurements> measurements_;
  std::map<int64_t, Eigen::Isometry3d> final_poses_;  // T_world_base of finalized keyframes
  std::map<int64_t, double> keyframe_stamps_;
  // Map clouds kept, compact, until the map is built from the final poses (loop closing offline,
  // --final-batch); their peak size is in report.json.
  std::map<int64_t, frontend::CompactCloud> batch_clouds_;
  std::shared_ptr<const frontend::CompactCloud::Rays> map_cloud_rays_;
  size_t batch_cloud_bytes_ = 0, peak_batch_cloud_bytes_ = 0;
  size_t peak_batch_clouds_ = 0;

  StageTimes times_;  // the pipeline's own stages
  int64_t map_insertions_ = 0;
  // RunKeyframesOnThreads(); last, so that they stop before the state their jobs use goes (the
  // completion thread first: its jobs post to the keyframe thread).
  std::unique_ptr<SerialWorker> keyframe_thread_;
  std::unique_ptr<SerialWorker> completion_thread_;
};

}  // namespace tofslam::pipeline
