// Full-batch refinement over every keyframe (slam_offline --final-batch): the same factors and
// noise models as the sliding window, but nothing marginalized. Landmark factors whose chi2 at
// the solution exceeds the window's gates are removed and the graph is solved again.
#pragma once

#include <map>
#include <vector>

#include "backend/estimator.h"

namespace tofslam::backend {

struct BatchOptions {
  int max_iterations = 100;
  double max_solve_time_s = 60.0;
  int outlier_rounds = 2;  // solve / remove landmark outliers rounds before the final solve
};

struct BatchResult {
  std::map<int64_t, Eigen::Isometry3d> T_world_base;  // per keyframe id
  EstimatorStats stats;
  double final_cost = 0.0;  // ½ Σ ρ(|r|²) at the solution
};

// `keyframes` in stamp order as they were sent to the estimator; `T_world_base_initial` the
// starting poses per keyframe id (e.g. the estimator's Poses()); keyframes without one start from
// chaining odometry/ICP. `options` as for CreateEstimator (window config: losses, gates, priors).
BatchResult OptimizeKeyframeGraph(const std::vector<KeyframeMeasurements>& keyframes,
                                  const std::map<int64_t, Eigen::Isometry3d>& T_world_base_initial,
                                  const EstimatorOptions& options, const BatchOptions& batch = {});

}  // namespace tofslam::backend
