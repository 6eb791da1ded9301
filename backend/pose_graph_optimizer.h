// Batch pose-graph optimization with Ceres (Levenberg-Marquardt, sparse Cholesky) of a g2o graph
// under either objective: chi2 (g2o's error with full information) or chordal (SE-Sync's F).
// The first vertex is held fixed (gauge). Initialization from the file's vertices (or chained
// odometry) or from the chordal relaxation (default: it avoids the local minima plain LM stalls
// in).
#pragma once

#include <map>
#include <string>

#include "backend/pose_graph.h"

namespace tofslam::backend {

enum class PoseGraphCost { kChi2, kChordal };
enum class PoseGraphInit { kChordal, kFile };
// The names on the command line and in the output: "chi2", "chordal"; "chordal", "file".
const char* PoseGraphCostName(PoseGraphCost cost);
const char* PoseGraphInitName(PoseGraphInit init);

struct PoseGraphOptions {
  PoseGraphCost cost = PoseGraphCost::kChordal;
  PoseGraphInit init = PoseGraphInit::kChordal;
  int max_iterations = 200;
  double max_solve_time_s = 600.0;
  double function_tolerance = 1e-12;
  std::string Validate() const;
};

struct PoseGraphResult {
  std::map<int, Eigen::Isometry3d> poses;
  double initial_F = 0.0, initial_chi2 = 0.0;  // at the initialization
  double F = 0.0, chi2 = 0.0;  // at the solution (both objectives, whatever was minimized)
  int iterations = 0;
  bool converged = false;
  double init_s = 0.0, solve_s = 0.0;  // wall time of the initialization and of Ceres
};

PoseGraphResult OptimizePoseGraph(const PoseGraph& graph, const PoseGraphOptions& options);

}  // namespace tofslam::backend
