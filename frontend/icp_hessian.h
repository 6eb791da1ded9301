// Shared by the ICP variants: analysis of the Gauss-Newton Hessian (normalized eigen-
// decomposition, degenerate directions, a solve that leaves degenerate directions untouched) and
// the information matrix.
#pragma once

#include <array>
#include <vector>

#include "sensors/geometry.h"

namespace tofslam::frontend {

struct HessianAnalysis {
  Vector6d eigenvalues = Vector6d::Zero();   // of S H S / sum_w, ascending
  Eigen::Matrix<double, 6, 6> eigenvectors;  // columns, in the scaled coordinates
  double length_scale_m = 1.0;               // L of S = diag(1,1,1,1/L,1/L,1/L)
  double sum_weights = 0.0;
  std::vector<Vector6d> degenerate_directions;  // unscaled, unit
};

// H = sum w J^T J over the correspondences, b = sum w J^T r; L = RMS range of the source points.
HessianAnalysis AnalyzeHessian(const Matrix6d& H, double sum_weights, double length_scale_m,
                               double degenerate_threshold);

// Which eigen-directions of `a` the Gauss-Newton step updates from the data alone: those whose
// normalized eigenvalue is at least `threshold` (the others stay at the guess).
using DirectionMask = std::array<bool, 6>;
DirectionMask ObservableDirections(const HessianAnalysis& a, double threshold);

// The step when the caller gave the guess's covariance Cov (tangent order [δp, δθ], right
// perturbation of the guess): the directions in `observable` from the data as above, and every
// other direction k (with lambda_k > 0) by the MAP step of the data and the guess as a prior,
//   data:  curvature lambda_k W / (f sigma)^2 along v_k (f = noise_factor: ICP residuals are
//          correlated, so the data is less certain than the Hessian says),
//   prior: variance v_k^T S^-1 Cov S^-1 v_k, centred on the guess (offset_from_guess = Log of
//          guess^-1 T, the current estimate's offset from it).
// Where the geometry pins a weak direction better than the guess, the data wins; where it does
// not (a flat wall's in-plane motion, constrained only by noise in the normals), the pose stays
// within about the guess's uncertainty of the guess instead of sliding along the wall.
// H_step / b: the system the step solves (noise-weighted or not), `geometry` its unweighted
// analysis.
// With `rows`, the data along a weak direction counts only the rows whose component along it,
// |(S J_i) . v_k|, is at least min_component, and none when fewer than min_rows are: the points
// that constrain it by their geometry (a pillar's side face), not the few degrees by which noise
// tilts every normal of a flat wall (summed over a wall, that looks like a weak constraint along
// it, and its gradient is whatever the association errors make it).
struct IcpRow {
  Vector6d J;      // of the step's system (noise-weighted when it is)
  double w = 0.0;  // robust weight
  double r = 0.0;  // residual
};
Vector6d SolveWithGuessPrior(const Matrix6d& H_step, const Vector6d& b,
                             const HessianAnalysis& geometry, const DirectionMask& observable,
                             const Matrix6d& guess_covariance, const Vector6d& offset_from_guess,
                             double sigma_residual_m, double noise_factor,
                             const std::vector<IcpRow>* rows = nullptr, double min_component = 0.0,
                             int min_rows = 0);

// Gauss-Newton step delta = -H^+ b restricted to the eigen-directions in `solve`.
Vector6d SolveObservable(const HessianAnalysis& a, const Vector6d& b, const DirectionMask& solve);

// The step of a weighted system (H_weighted, b_weighted) restricted to the span of the
// eigen-directions in `solve` of `geometry` (the analysis of the unweighted Hessian): noise
// weights change how much each point counts, not which directions the geometry constrains.
Vector6d SolveInSubspace(const Matrix6d& H_weighted, const Vector6d& b_weighted,
                         const HessianAnalysis& geometry, const DirectionMask& solve);

}  // namespace tofslam::frontend
