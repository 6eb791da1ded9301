// Relocalization from a streak of rejected landmark fixes (issue 20, item 5). When the estimate
// has drifted or been carried away beyond its own covariance (wheel slip, a kidnap), every tag
// observation fails its gate and is thrown away, so the estimator never comes back. A rejected
// observation of a known tag still implies an absolute base pose (eq. 6); the streak keeps them,
// moves each to the newest keyframe with the estimator's own relative motion (which stays locally
// right when the absolute pose is wrong), and, when they agree with each other -- two or more
// distinct tags, or one tag over several keyframes -- says where the newest keyframe really is.
// Shared by the sliding window and the Kalman filter (planar agreement; no Ceres here).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <map>
#include <optional>
#include <vector>

#include "backend/estimator_config.h"
#include "sensors/measurements.h"

namespace tofslam::backend {

struct RejectedFix {
  int64_t keyframe_id = 0;
  double stamp = 0.0;
  LandmarkObservation observation;
  Eigen::Isometry3d T_world_base_fix = Eigen::Isometry3d::Identity();  // eq. (6)
};

struct RelocalizationFix {
  Eigen::Isometry3d T_world_base_newest = Eigen::Isometry3d::Identity();  // where it really is
  std::vector<RejectedFix> agreeing;                                      // the fixes that say so
  int distinct_tags = 0;
};

class RejectionStreak {
 public:
  explicit RejectionStreak(const RelocalizationConfig& config) : config_(config) {}

  void Add(const RejectedFix& fix);
  // A landmark passed its gate: the estimate agrees with the world again.
  void Clear() { fixes_.clear(); }
  bool empty() const { return fixes_.empty(); }

  // T_world_base_estimate: the estimator's current pose of each keyframe (those of the streak
  // and the newest). Empty when no agreeing set is large enough.
  std::optional<RelocalizationFix> Check(
      const std::map<int64_t, Eigen::Isometry3d>& T_world_base_estimate,
      int64_t newest_keyframe_id) const;

 private:
  RelocalizationConfig config_;
  std::vector<RejectedFix> fixes_;
};

}  // namespace tofslam::backend
