#include "apps/pipeline/view_feed.h"

namespace tofslam::pipeline {

nlohmann::json ViewInfo(const RunConfig& run, const std::string& server) {
  const CameraIntrinsics& k = run.tof.intrinsics;
  const Eigen::Vector3d p = run.T_base_cam.translation();
  const Eigen::Quaterniond q(run.T_base_cam.rotation());
  return {{"server", server},
          {"run", run.name},
          {"camera",
           {{"width_px", k.width_px},
            {"height_px", k.height_px},
            {"fx_px", k.fx_px},
            {"fy_px", k.fy_px},
            {"cx_px", k.cx_px},
            {"cy_px", k.cy_px},
            {"max_range_m", run.tof.max_range_m}}},
          {"T_base_cam", {{"p", {p.x(), p.y(), p.z()}}, {"q", {q.x(), q.y(), q.z(), q.w()}}}}};
}

ViewFeed::ViewFeed(view::ViewHub* hub, const RunConfig& run,
                   const std::optional<LandmarkMap>& landmarks)
    : hub_(hub),
      T_gtframe_base_(run.groundtruth_frame == GroundTruthFrame::kCamera
                          ? run.T_base_cam.inverse()
                          : Eigen::Isometry3d::Identity()),
      landmarks_(landmarks ? *landmarks : LandmarkMap{}) {
  hub_->PublishTags(landmarks_, tag_last_seen_, tag_observed_);
}

void ViewFeed::OnPose(double stamp, const Eigen::Isometry3d& T_world_gtframe) {
  // The estimators give no covariance at this interface yet: the message says null.
  hub_->PublishPose(stamp, T_world_gtframe * T_gtframe_base_);
}

void ViewFeed::AfterDepth(const SlamPipeline& pipeline) {
  const std::vector<KeyframeMeasurements>& ms = pipeline.measurements();
  if (ms.size() == measurements_seen_) return;
  const std::map<int64_t, Eigen::Isometry3d> poses = pipeline.estimator().Poses();  // T_world_base
  bool tags_changed = false;
  for (; measurements_seen_ < ms.size(); ++measurements_seen_) {
    const KeyframeMeasurements& m = ms[measurements_seen_];
    keyframe_stamps_[m.keyframe_id] = m.stamp;
    const auto pose = poses.find(m.keyframe_id);
    for (const LandmarkObservation& o : m.landmarks) {
      tag_last_seen_[o.tag_id] = m.stamp;
      if (pose != poses.end()) {
        tag_observed_[o.tag_id] = pose->second * pipeline.run_config().T_base_cam * o.T_cam_tag;
      }
      tags_changed = true;
    }
  }
  std::vector<StampedPose> trajectory;
  trajectory.reserve(poses.size());
  for (const auto& [id, T] : poses) {
    const auto st = keyframe_stamps_.find(id);
    if (st != keyframe_stamps_.end()) trajectory.push_back({st->second, T});
  }
  hub_->PublishTrajectory(trajectory);
  if (tags_changed) hub_->PublishTags(landmarks_, tag_last_seen_, tag_observed_);
}

void ViewFeed::Status(const SlamPipeline& pipeline, double frames_per_s, double latency_ms,
                      int64_t dropped) {
  const frontend::FrontendCounters& c = pipeline.counters();
  view::ViewStatus s;
  s.frames_per_s = frames_per_s;
  s.latency_ms = latency_ms;
  s.frames = c.depth_frames;
  s.dropped = dropped;
  for (const auto& [reason, n] : c.rejections) s.rejections += n;
  for (const auto& [reason, n] : pipeline.estimator().Stats().rejections) s.rejections += n;
  s.keyframes = c.keyframes;
  if (const LoopClosing* loop = pipeline.loop_closing()) s.loop_closures = loop->accepted();
  hub_->PublishStatus(s);
}

}  // namespace tofslam::pipeline
