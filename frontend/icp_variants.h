// Internal to the ICP: the prepared problem shared by the two variants (icp_point_to_plane.cc,
// icp_point_to_point.cc). Not part of the public API; use IcpRegistration.
#pragma once

#include <vector>

#include "frontend/icp_registration.h"

namespace tofslam::frontend {

struct IcpProblem {
  const IcpConfig* config = nullptr;
  const PointCloud* source = nullptr;
  std::vector<int> selected;  // indices into source
  const IcpTarget* target = nullptr;
  bool projective = false;
  double length_scale_m = 1.0;                 // RMS range of the selected source points
  const Matrix6d* guess_covariance = nullptr;  // of the guess, when the caller knows it

  // Target point associated with q (target frame) or -1; dist2 = squared point distance.
  int Associate(const Eigen::Vector3f& q, float* dist2) const {
    return projective ? target->Projective(q, config->projective_window_px, dist2)
                      : target->Nearest(q, dist2);
  }
};

IcpResult AlignPointToPlane(const IcpProblem& problem, const Eigen::Isometry3d& guess);
IcpResult AlignPointToPointSvd(const IcpProblem& problem, const Eigen::Isometry3d& guess);

// Fills result.information / eigenvalues / degenerate directions from the final Hessian.
void FillInformation(const IcpConfig& config, const Matrix6d& H, double sum_weights,
                     double sum_weighted_r2, double length_scale_m, double dof_per_residual,
                     IcpResult* result);

}  // namespace tofslam::frontend
