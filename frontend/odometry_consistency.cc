#include "frontend/odometry_consistency.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "sensors/covariance.h"

namespace tofslam::frontend {

namespace {

// Regularized lower incomplete gamma P(a, x) by its power series (converges for every x; the
// arguments here are small: a <= 3, x <= a few hundred).
double LowerRegularizedGamma(double a, double x) {
  if (x <= 0) return 0.0;
  double term = 1.0 / a, sum = term;
  for (int n = 1; n < 2000; ++n) {
    term *= x / (a + n);
    sum += term;
    if (term < sum * 1e-15) break;
  }
  return std::min(1.0, std::exp(a * std::log(x) - x - std::lgamma(a)) * sum);
}

}  // namespace

std::string OdometryConsistencyConfig::Validate() const {
  if (!(min_information_ratio > 0) || !std::isfinite(min_information_ratio)) {
    return "min_information_ratio: must be positive";
  }
  if (!(false_alarm_probability > 0 && false_alarm_probability < 1)) {
    return "false_alarm_probability: must be in (0, 1)";
  }
  if (!(inflation_factor >= 1) || !std::isfinite(inflation_factor)) {
    return "inflation_factor: must be >= 1";
  }
  if (!(max_encoder_gap_s >= 0) || !std::isfinite(max_encoder_gap_s)) {
    return "max_encoder_gap_s: must be >= 0 (0 disables the check)";
  }
  if (!(max_guess_extrapolation_s >= 0) || !std::isfinite(max_guess_extrapolation_s)) {
    return "max_guess_extrapolation_s: must be >= 0 (0 disables the check)";
  }
  return "";
}

double ChiSquareQuantile(int dof, double alpha) {
  if (dof <= 0 || !(alpha > 0 && alpha < 1)) return 0.0;
  const double a = 0.5 * dof;
  double lo = 0.0, hi = 1.0;
  while (1.0 - LowerRegularizedGamma(a, 0.5 * hi) > alpha && hi < 1e6) hi *= 2.0;
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (1.0 - LowerRegularizedGamma(a, 0.5 * mid) > alpha) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return 0.5 * (lo + hi);
}

OdometryConsistencyResult CheckOdometryAgainstIcp(const Eigen::Isometry3d& T_odometry,
                                                  const Matrix6d& cov_odometry,
                                                  const Eigen::Isometry3d& T_icp,
                                                  const Matrix6d& info_icp,
                                                  const OdometryConsistencyConfig& config) {
  OdometryConsistencyResult r;
  r.odometry_covariance = cov_odometry;
  if (!config.enabled) return r;
  // 1. Whiten by the odometry: Σ_o = L Lᵀ.
  const Eigen::LLT<Matrix6d> llt(0.5 * (cov_odometry + cov_odometry.transpose()));
  if (llt.info() != Eigen::Success) return r;
  const Matrix6d L = llt.matrixL();
  const Matrix6d L_inv = L.inverse();
  // 2. ICP information per unit of odometry information: eigen-directions of Lᵀ Λ_i L.
  Eigen::SelfAdjointEigenSolver<Matrix6d> es(L.transpose() *
                                             (0.5 * (info_icp + info_icp.transpose())) * L);
  if (es.info() != Eigen::Success) return r;
  std::vector<int> observed;
  for (int i = 0; i < 6; ++i) {
    if (es.eigenvalues()[i] >= config.min_information_ratio) observed.push_back(i);
  }
  r.checked = true;
  r.observed_dims = static_cast<int>(observed.size());
  if (observed.empty()) return r;  // ICP blind everywhere: nothing to compare
  Eigen::MatrixXd U(6, r.observed_dims);
  for (int k = 0; k < r.observed_dims; ++k) U.col(k) = es.eigenvectors().col(observed[k]);
  // 3. Mahalanobis distance of the difference in the observed subspace, with both covariances.
  const Vector6d y = L_inv * LogSE3(T_odometry.inverse() * T_icp);
  const Matrix6d S_full =
      Matrix6d::Identity() + L_inv * RegularizedInverse(info_icp) * L_inv.transpose();
  const Eigen::VectorXd z = U.transpose() * y;
  const Eigen::MatrixXd S = U.transpose() * S_full * U;
  r.chi2 = z.dot(S.ldlt().solve(z));
  r.gate_chi2 = ChiSquareQuantile(r.observed_dims, config.false_alarm_probability);
  r.consistent = std::isfinite(r.chi2) && r.chi2 <= r.gate_chi2;
  if (!r.consistent) {
    // 4. Drop the odometry where ICP observes: Σ_o' = L (I + k U Uᵀ) Lᵀ.
    const Matrix6d inflate = Matrix6d::Identity() + config.inflation_factor * (U * U.transpose());
    r.odometry_covariance = L * inflate * L.transpose();
    r.odometry_covariance = 0.5 * (r.odometry_covariance + r.odometry_covariance.transpose());
  }
  return r;
}

void EncoderGapMonitor::Add(double stamp) {
  if (!std::isfinite(stamp)) return;
  if (have_last_ && max_gap_s_ > 0 && stamp - last_ > max_gap_s_) gaps_.push_back({last_, stamp});
  if (!have_last_ || stamp > last_) last_ = stamp;
  have_last_ = true;
}

bool EncoderGapMonitor::GapWithin(double t0, double t1) const {
  const double lo = std::min(t0, t1), hi = std::max(t0, t1);
  for (const auto& [a, b] : gaps_) {
    if (a < hi && b > lo) return true;
  }
  return false;
}

void EncoderGapMonitor::DropBefore(double t) {
  gaps_.erase(
      std::remove_if(gaps_.begin(), gaps_.end(), [t](const auto& g) { return g.second < t; }),
      gaps_.end());
}

}  // namespace tofslam::frontend
