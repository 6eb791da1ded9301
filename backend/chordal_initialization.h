// Chordal relaxation initialization of a pose graph (Carlone et al., ICRA 2015): rotations from the
// linear least squares Σ κ ‖R_j − R_i R̃_ij‖²_F with the anchor fixed, projected to SO(d), then
// translations from the linear least squares Σ τ ‖t_j − t_i − R_i t̃_ij‖². Eigen sparse only.
#pragma once

#include <map>

#include "backend/pose_graph.h"

namespace tofslam::backend {

// Poses for every vertex of `graph`; the vertex `anchor_id` keeps its pose from graph.vertices.
std::map<int, Eigen::Isometry3d> ChordalInitialization(const PoseGraph& graph, int anchor_id);

}  // namespace tofslam::backend
