// Shared by the ICP variants: analysis of the Gauss-Newton Hessian (normalized eigen-
// decomposition, degenerate directions, a solve that leaves degenerate directions untouched) and
// the information matrix.
#pragma once

#include <vector>

#include "sensors/geometry.h"

namespace tofslam::frontend {

struct HessianAnalysis {
  Vector6d eigenvalues = Vector6d::Zero();       // of S H S / sum_w, ascending
  Eigen::Matrix<double, 6, 6> eigenvectors;      // columns, in the scaled coordinates
  double length_scale_m = 1.0;                   // L of S = diag(1,1,1,1/L,1/L,1/L)
  double sum_weights = 0.0;
  std::vector<Vector6d> degenerate_directions;   // unscaled, unit
};

// H = sum w J^T J over the correspondences, b = sum w J^T r; L = RMS range of the source points.
HessianAnalysis AnalyzeHessian(const Matrix6d& H, double sum_weights, double length_scale_m,
                               double degenerate_threshold);

// Gauss-Newton step delta = -H^+ b restricted to the non-degenerate eigen-directions.
Vector6d SolveObservable(const HessianAnalysis& a, const Vector6d& b, double degenerate_threshold);

// The step of a weighted system (H_weighted, b_weighted) restricted to the span of the
// non-degenerate eigen-directions of `geometry` (the analysis of the unweighted Hessian): noise
// weights change how much each point counts, not which directions the geometry constrains.
Vector6d SolveInSubspace(const Matrix6d& H_weighted, const Vector6d& b_weighted,
                         const HessianAnalysis& geometry, double degenerate_threshold);

}  // namespace tofslam::frontend
