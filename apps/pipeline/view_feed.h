// Feeds slam_live's state to the browser view (apps/view/view_hub.h): the current pose of every
// processed frame, the keyframe trajectory when it changes, the tags seen, and a status line once
// a second. Runs on the pipeline thread, does not wait for clients.
#pragma once

#include <map>
#include <nlohmann/json.hpp>

#include "apps/pipeline/slam_pipeline.h"
#include "apps/view/view_hub.h"

namespace tofslam::pipeline {

// The hello message's description of the robot: camera intrinsics (frustum) and T_base_cam.
nlohmann::json ViewInfo(const RunConfig& run, const std::string& server);

class ViewFeed {
 public:
  ViewFeed(view::ViewHub* hub, const RunConfig& run, const std::optional<LandmarkMap>& landmarks);

  // on_pose: T_world_gtframe of the frame just processed (the groundtruth frame of the run).
  void OnPose(double stamp, const Eigen::Isometry3d& T_world_gtframe);
  // After each depth frame: trajectory and tags when a keyframe was added.
  void AfterDepth(const SlamPipeline& pipeline);
  // Once a second at most (the runner's own counters).
  void Status(const SlamPipeline& pipeline, double frames_per_s, double latency_ms,
              int64_t dropped);

 private:
  view::ViewHub* hub_;
  Eigen::Isometry3d T_gtframe_base_;
  LandmarkMap landmarks_;
  size_t measurements_seen_ = 0;
  std::map<int64_t, double> keyframe_stamps_;
  std::map<int, double> tag_last_seen_;
  std::map<int, Eigen::Isometry3d> tag_observed_;  // T_world_tag, from the latest sighting
};

}  // namespace tofslam::pipeline
