#include "backend/keyframe_graph_batch.h"

#include <stdexcept>

#include "backend/sliding_window_smoother.h"

namespace tofslam::backend {

BatchResult OptimizeKeyframeGraph(const std::vector<KeyframeMeasurements>& keyframes,
                                  const std::map<int64_t, Eigen::Isometry3d>& T_world_base_initial,
                                  const EstimatorOptions& options, const BatchOptions& batch) {
  if (auto e = options.window.Validate(); !e.empty()) throw std::invalid_argument(e);
  EstimatorOptions o = options;
  o.window.window_size = 0;  // never marginalize
  o.window.linear_solver = WindowConfig::LinearSolver::kSparse;
  SlidingWindowSmoother graph(o);
  Eigen::Isometry3d T_prev = Eigen::Isometry3d::Identity();
  bool first = true;
  for (const KeyframeMeasurements& m : keyframes) {
    Eigen::Isometry3d guess = T_prev;
    auto it = T_world_base_initial.find(m.keyframe_id);
    if (it != T_world_base_initial.end()) {
      guess = it->second;
    } else if (!first && m.odometry.has_value()) {
      guess = T_prev * m.odometry->T_a_b;
    } else if (!first && m.icp.has_value()) {
      guess = T_prev * m.icp->T_a_b;
    }
    graph.AddKeyframeUnsolved(m, guess);
    T_prev = graph.LatestPose();
    first = false;
  }
  BatchResult result;
  result.final_cost = graph.Solve(batch.max_iterations, batch.max_solve_time_s);
  for (int round = 0; round < batch.outlier_rounds; ++round) {
    if (graph.RemoveLandmarkOutliers() == 0) break;
    result.final_cost = graph.Solve(batch.max_iterations, batch.max_solve_time_s);
  }
  result.T_world_base = graph.Poses();
  result.stats = graph.Stats();
  return result;
}

}  // namespace tofslam::backend
