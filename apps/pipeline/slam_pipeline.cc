#include "apps/pipeline/slam_pipeline.h"

#include <algorithm>
#include <opencv2/core/utility.hpp>
#include <stdexcept>

namespace tofslam::pipeline {

SlamPipeline::SlamPipeline(const RunConfig& run, const std::optional<LandmarkMap>& landmarks,
                           const PipelineConfig& config)
    : run_(run), config_(config) {
  const std::string err = config_.Validate();
  if (!err.empty()) throw std::invalid_argument("pipeline config: " + err);
  // The pipeline spreads its stages over its own threads (--threads). OpenCV's TBB pool would add
  // a worker that spins (sched_yield, 29 000 calls in the main job) after each parallel colour
  // conversion, on the core the other stage needs: OpenCV runs serially inside the pipeline.
  cv::setNumThreads(0);
  T_base_cam_ = run_.T_base_cam;
  const LandmarkMap lm = landmarks.value_or(LandmarkMap{});
  estimator_options_ = config_.estimator;
  // The planar-motion prior holds for wheeled robots; a run without wheel odometry (hand-held
  // RGB-D, 7-Scenes) moves in 6 DoF, and so does one whose reported odometry is not planar.
  const bool planar_odometry = run_.has_odometry_increments && config_.pose_odometry.planar;
  if (!run_.has_wheels && !planar_odometry) estimator_options_.window.planar_prior = false;
  estimator_options_.T_base_cam = T_base_cam_;
  estimator_options_.landmarks = lm;
  estimator_ = backend::CreateEstimator(config_.mode, estimator_options_);
  frontend_ = std::make_unique<frontend::KeyframeFrontend>(run_, lm, config_,
                                                           estimator_options_.T_world_base_initial);
  if (config_.build_map) map_ = std::make_unique<map::ColorVoxelMap>(config_.map);
  frontend_->set_map_clouds(config_.build_map);
  if (config_.mode == backend::EstimatorMode::kWindow && config_.loop_closure.detector.enabled &&
      config_.use_icp) {
    const frontend::KeyframeFrontend* f = frontend_.get();
    loop_ = std::make_unique<LoopClosing>(
        config_.loop_closure, estimator_options_, run_.tof, frontend_->icp_cloud_config(),
        config_.icp, [f](const Matrix6d& info_cam, const Eigen::Isometry3d& T_a_b) {
          return f->IcpInformationToBase(info_cam, T_a_b);
        });
    if (run_.has_rgb) loop_->EnableAppearance(run_.rgb, run_.T_cam_rgb);
  }
}

void SlamPipeline::SetMapSink(MapSink sink) {
  map_sink_ = std::move(sink);
  map_.reset();
  frontend_->set_map_clouds(static_cast<bool>(map_sink_));
}

SlamPipeline::~SlamPipeline() = default;

StageTimes SlamPipeline::times() const {
  StageTimes all = frontend_->times();
  all.AddAll(times_);
  return all;
}

nlohmann::json SlamPipeline::landmark_report() const {
  const frontend::LandmarkObserverStats* stats = frontend_->landmark_stats();
  if (!stats) return nullptr;
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [k, v] : frontend::ToJsonCounts(*stats)) j[k] = v;
  return j;
}

void SlamPipeline::OnEncoder(const EncoderSample& sample) {
  frontend_->AddEncoder(sample);
  ProcessReadyFrames(false);
}

void SlamPipeline::OnOdometryPose(const OdometryPoseSample& sample) {
  frontend_->AddOdometryPose(sample);
  ProcessReadyFrames(false);
}

void SlamPipeline::OnColor(ColorImage image) { frontend_->AddColor(std::move(image)); }

void SlamPipeline::OnColorLazy(double stamp, std::function<ColorImage()> load) {
  frontend_->AddColorLazy(stamp, std::move(load));
}

void SlamPipeline::OnDepth(DepthFrame frame, std::optional<frontend::PreparedFrame> prepared) {
  pending_depth_.push_back({std::move(frame), std::move(prepared)});
  ProcessReadyFrames(false);
}

frontend::PreparedFrame SlamPipeline::PrepareFrame(const DepthFrame& frame,
                                                   StageTimes* times) const {
  return frontend_->PrepareFrame(frame, times);
}

void SlamPipeline::ProcessReadyFrames(bool flush) {
  while (!pending_depth_.empty()) {
    if (!flush && !frontend_->OdometryReady(pending_depth_.front().frame.stamp)) return;
    PendingDepth d = std::move(pending_depth_.front());
    pending_depth_.pop_front();
    ProcessDepth(d.frame, std::move(d.prepared));
  }
}

// Frontend first; a keyframe then goes to the estimator and, once final, to the map.
void SlamPipeline::ProcessDepth(const DepthFrame& frame,
                                std::optional<frontend::PreparedFrame> prepared) {
  frontend::FrameResult r = frontend_->AddDepth(frame, std::move(prepared));
  frames_.push_back({r.stamp, r.keyframe_id, r.T_kf_frame});
  if (r.keyframe && completion_thread_) {
    auto kf = std::make_shared<frontend::FrameResult>(std::move(r));
    completion_thread_->Post([this, kf] {
      frontend_->CompleteKeyframe(kf.get());
      keyframe_thread_->Post([this, kf] { AddKeyframe(std::move(*kf)); });
    });
  } else if (r.keyframe) {
    AddKeyframe(std::move(r));
  } else if (on_pose) {
    on_pose(r.stamp, estimator_->LatestPose() * r.T_kf_frame * GtFrameOffset());
  }
}

void SlamPipeline::AddKeyframe(frontend::FrameResult result) {
  const KeyframeMeasurements& m = *result.keyframe;
  {
    ScopedStage s(&times_, "estimator");
    estimator_->AddKeyframe(m);
  }
  const LoopClosing::KeyframeColor color{result.keyframe_rgb.get(), result.T_camdepth_camrgb};
  if (loop_ && loop_->OnKeyframe(m, result.icp_cloud_cam, color, estimator_.get(), &times_)) {
    SendCorrectedPoses();
  }
  measurements_.push_back(m);
  keyframe_stamps_[m.keyframe_id] = m.stamp;
  unfinalized_clouds_[m.keyframe_id] = std::move(result.map_cloud_cam);
  if (on_pose) on_pose(m.stamp, estimator_->LatestPose() * GtFrameOffset());
  InsertFinalized();
}

void SlamPipeline::InsertFinalized() {
  std::vector<backend::FinalizedKeyframe> done;
  {
    ScopedStage s(&times_, "estimator");
    done = estimator_->TakeFinalized();
  }
  for (const backend::FinalizedKeyframe& f : done) {
    final_poses_[f.keyframe_id] = f.T_world_base;
    auto it = unfinalized_clouds_.find(f.keyframe_id);
    if (it == unfinalized_clouds_.end()) continue;
    PointCloud& cloud = it->second;
    if (map_sink_ && !cloud.empty()) {
      map_sink_(f.keyframe_id, std::move(cloud), f.T_world_base * T_base_cam_);
      ++map_insertions_;
    } else if (map_ && !DeferMap() && !cloud.empty()) {
      ScopedStage s(&times_, "map_insert");
      map_->Insert(cloud, f.T_world_base * T_base_cam_);
      ++map_insertions_;
    }
    if (DeferMap()) StoreCloud(f.keyframe_id, cloud);
    unfinalized_clouds_.erase(it);
  }
}

void SlamPipeline::RunKeyframesOnThreads() {
  if (on_pose || map_sink_ || map_poses_sink_) {
    throw std::logic_error("SlamPipeline: keyframes on threads with a pose or map sink");
  }
  if (completion_thread_) return;
  keyframe_thread_ = std::make_unique<SerialWorker>("tofslam-backend");
  completion_thread_ = std::make_unique<SerialWorker>("tofslam-keyframe");
  frontend_->set_deferred_completion(true);
}

void SlamPipeline::Finish() {
  ProcessReadyFrames(true);
  if (completion_thread_) {
    completion_thread_->Drain();
    keyframe_thread_->Drain();
  }
  {
    ScopedStage s(&times_, "estimator");
    estimator_->Finish();
  }
  InsertFinalized();
  for (const auto& [id, T] : estimator_->Poses()) {
    if (!final_poses_.count(id)) final_poses_[id] = T;
  }
  // The trajectory after the global graph's last optimization (with --final-batch, solved to
  // convergence: it is the batch, closures and odometry faults included), and the map rebuilt
  // from it.
  if (loop_ && loop_->Finish(estimator_.get(), &times_, config_.final_batch)) {
    for (const auto& [id, T] : loop_->Poses()) final_poses_[id] = T;
    SendCorrectedPoses();
  }
  if (loop_) InsertDeferredClouds();
}

void SlamPipeline::ReplaceKeyframePoses(const std::map<int64_t, Eigen::Isometry3d>& poses) {
  for (const auto& [id, T] : poses) final_poses_[id] = T;
  if (config_.final_batch) InsertDeferredClouds();
}

void SlamPipeline::SendCorrectedPoses() {
  if (!map_poses_sink_) return;
  std::map<int64_t, Eigen::Isometry3d> T_world_cam;
  for (const auto& [id, T] : loop_->Poses()) T_world_cam[id] = T * T_base_cam_;
  map_poses_sink_(std::move(T_world_cam));
}

std::shared_ptr<const frontend::CompactCloud::Rays> SlamPipeline::MapCloudRays() {
  if (!map_cloud_rays_) {
    map_cloud_rays_ = frontend::CloudRays(run_.tof, frontend_->map_cloud_config());
  }
  return map_cloud_rays_;
}

void SlamPipeline::StoreCloud(int64_t keyframe_id, const PointCloud& cloud) {
  frontend::CompactCloud& stored = batch_clouds_[keyframe_id];
  stored = frontend::CompactCloud(cloud, MapCloudRays());
  batch_cloud_bytes_ += stored.MemoryBytes();
  peak_batch_cloud_bytes_ = std::max(peak_batch_cloud_bytes_, batch_cloud_bytes_);
  peak_batch_clouds_ = std::max(peak_batch_clouds_, batch_clouds_.size());
}

void SlamPipeline::InsertDeferredClouds() {
  if (map_) {
    for (auto& [id, stored] : batch_clouds_) {
      auto it = final_poses_.find(id);
      if (it == final_poses_.end() || stored.empty()) continue;
      ScopedStage s(&times_, "map_insert");
      map_->Insert(stored.Expand(), it->second * T_base_cam_);
      ++map_insertions_;
    }
    batch_clouds_.clear();
    batch_cloud_bytes_ = 0;
  }
}

Eigen::Isometry3d SlamPipeline::GtFrameOffset() const {
  return run_.groundtruth_frame == GroundTruthFrame::kCamera ? T_base_cam_
                                                             : Eigen::Isometry3d::Identity();
}

std::vector<StampedPose> SlamPipeline::FrameTrajectory() const {
  std::vector<StampedPose> out;
  out.reserve(frames_.size());
  const Eigen::Isometry3d offset = GtFrameOffset();
  for (const FrameRecord& f : frames_) {
    auto it = final_poses_.find(f.keyframe_id);
    if (it == final_poses_.end()) continue;
    out.push_back({f.stamp, it->second * f.T_kf_frame * offset});
  }
  return out;
}

std::vector<StampedPose> SlamPipeline::KeyframeTrajectory() const {
  std::vector<StampedPose> out;
  const Eigen::Isometry3d offset = GtFrameOffset();
  for (const auto& [id, T] : final_poses_) {
    auto st = keyframe_stamps_.find(id);
    if (st != keyframe_stamps_.end()) out.push_back({st->second, T * offset});
  }
  std::sort(out.begin(), out.end(),
            [](const StampedPose& a, const StampedPose& b) { return a.stamp < b.stamp; });
  return out;
}

}  // namespace tofslam::pipeline
