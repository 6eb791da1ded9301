// Pose graphs in g2o text format (VERTEX_SE2 / EDGE_SE2, VERTEX_SE3:QUAT / EDGE_SE3:QUAT) and the
// two objectives we report: g2o's chi2 (log-map rotation error, full information) and SE-Sync's
// chordal objective F (Rosen et al. 2019), whose certified optima are published.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <map>
#include <string>
#include <vector>

namespace tofslam::backend {

struct PoseGraphEdge {
  int i = 0, j = 0;  // T_i_j measured: pose j in frame i
  Eigen::Isometry3d T_i_j = Eigen::Isometry3d::Identity();
  Eigen::MatrixXd information;  // 3x3 (x, y, theta) or 6x6 (x y z, rotation)
  int line = 0;                 // line in the file it was read from
};

struct PoseGraph {
  int dimension = 0;                          // 2 or 3
  std::map<int, Eigen::Isometry3d> vertices;  // 2D poses with z = 0 and a yaw-only rotation
  bool has_vertex_lines = false;              // false: vertices were chained from edges
  std::vector<PoseGraphEdge> edges;
};

// Throws InputError "file:line: what" on a malformed line, an unknown tag, mixed 2D/3D, an edge
// to a missing vertex or an edge list that cannot be chained, a self-loop edge, a quaternion that
// is not of unit norm, an information matrix that is not positive definite (a zero or negative
// definite one would make the optimizer divide by zero), and vertices that no chain of edges
// connects to the first one (their gauge would be undetermined).
PoseGraph ReadG2o(const std::string& path);
// Writes vertices (in the graph's dimension) and the edges, atomically.
void WriteG2o(const std::string& path, const PoseGraph& graph,
              const std::map<int, Eigen::Isometry3d>& poses);

// SE-Sync weights of an edge: tau (translation) and kappa (rotation), from its information.
void ChordalWeights(const PoseGraphEdge& e, int dimension, double* tau, double* kappa);
// F = Σ κ ‖R_j − R_i R̃_ij‖²_F + τ ‖t_j − t_i − R_i t̃_ij‖².
double ChordalObjective(const PoseGraph& graph, const std::map<int, Eigen::Isometry3d>& poses);
// chi2 = Σ eᵀ Ω e, e = [R̃ᵀ(R_iᵀ(t_j − t_i) − t̃); Log(R̃ᵀ R_iᵀ R_j)] (2D: x, y, wrapped dtheta).
double Chi2Objective(const PoseGraph& graph, const std::map<int, Eigen::Isometry3d>& poses);

}  // namespace tofslam::backend
