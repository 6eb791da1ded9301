// Wheel-slip and odometry-outlier detection: each keyframe's wheel increment is compared with the
// ICP increment in the directions ICP observes well, and the odometry loses its information in
// those directions when the two disagree (ICP then carries them); where ICP is blind (along a
// flat wall) the wheels are the only source and are kept as they are.
//
// The test, for T_odo (covariance Σ_o) and T_icp (covariance Σ_i), both T_a_b with right
// perturbations in frame b (sensors/geometry.h tangent [δp, δθ]):
//   δ = Log(T_odo⁻¹ T_icp),  Σ_o = L Lᵀ,  y = L⁻¹ δ          (odometry-whitened difference)
//   Lᵀ Σ_i⁻¹ L = V diag(λ) Vᵀ                              (ICP information per unit of
//                                                            odometry information, direction-wise)
//   U = the eigenvectors with λ ≥ min_information_ratio     (ICP's well-observed subspace)
//   χ² = zᵀ (Uᵀ (I + L⁻¹ Σ_i L⁻ᵀ) U)⁻¹ z,   z = Uᵀ y        (Mahalanobis with both covariances)
// and χ² above the chi-square quantile (dof = dim U) flags the odometry. The flagged odometry's
// covariance becomes L (I + k U Uᵀ) Lᵀ: its variance in the observed directions grows by the
// factor k, while the blind directions keep their information.
//
// A second check: an interval that spans an encoder dropout (no samples for longer than
// max_encoder_gap_s: sensor off, robot lifted) is not a measurement of the motion at all.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "sensors/geometry.h"

namespace tofslam::frontend {

struct OdometryConsistencyConfig {
  bool enabled = true;
  // A direction counts as observed by ICP when ICP's information there is at least this fraction
  // of the odometry's (then the test has power: the difference's variance is at most
  // 1 + 1 / ratio odometry variances).
  double min_information_ratio = 0.5;
  // False-alarm probability of the chi-square test per keyframe (quantile for dim U dof).
  double false_alarm_probability = 0.001;
  // Variance factor k applied to the odometry in the observed directions when flagged
  // (1e6: the odometry's sigma there grows 1000 times, i.e. it is dropped there).
  double inflation_factor = 1e6;
  // Encoder samples further apart than this (s) mark a dropout; 0 disables the check.
  double max_encoder_gap_s = 0.5;
  // Without odometry, ICP starts from the last frame-to-frame motion extrapolated over the time
  // since the last frame; beyond this many seconds (a camera dropout, a kidnap) that guess means
  // nothing and the ICP result is not used ("icp_no_motion_guess"); 0 disables the check.
  double max_guess_extrapolation_s = 1.0;
  std::string Validate() const;
};

struct OdometryConsistencyResult {
  bool checked = false;   // both measurements present and the check enabled
  int observed_dims = 0;  // dim U
  double chi2 = 0.0;
  double gate_chi2 = 0.0;
  bool consistent = true;                           // false: odometry flagged
  Matrix6d odometry_covariance = Matrix6d::Zero();  // to use (inflated when flagged)
};

// The test above. cov_odometry and info_icp are in frame b of their T_a_b.
OdometryConsistencyResult CheckOdometryAgainstIcp(const Eigen::Isometry3d& T_odometry,
                                                  const Matrix6d& cov_odometry,
                                                  const Eigen::Isometry3d& T_icp,
                                                  const Matrix6d& info_icp,
                                                  const OdometryConsistencyConfig& config);

// Upper quantile of the chi-square distribution with `dof` degrees of freedom: the x with
// P(X > x) = alpha (bisection on the regularized incomplete gamma function).
double ChiSquareQuantile(int dof, double alpha);

// Encoder dropouts: fed every encoder stamp in order, remembers the intervals longer than
// max_gap_s without a sample (bounded: intervals older than a given stamp can be dropped).
class EncoderGapMonitor {
 public:
  explicit EncoderGapMonitor(double max_gap_s) : max_gap_s_(max_gap_s) {}
  void Add(double stamp);
  // Whether [t0, t1] overlaps a dropout.
  bool GapWithin(double t0, double t1) const;
  void DropBefore(double t);
  size_t gaps() const { return gaps_.size(); }

 private:
  double max_gap_s_;
  double last_ = 0.0;
  bool have_last_ = false;
  std::vector<std::pair<double, double>> gaps_;
};

}  // namespace tofslam::frontend
