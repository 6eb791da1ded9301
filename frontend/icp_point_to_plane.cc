// Point-to-plane ICP by Gauss-Newton with a robust kernel (iteratively reweighted least squares).
//   residual    r_i = n_j . (T p_i - q_j)      (n_j, q_j: associated target normal and point)
//   perturbation T = T̂ Exp(δ), δ = [δp, δθ]   =>  J_i = [a^T, (p_i x a)^T],  a = R̂^T n_j
//   step        δ = -(Σ w J^T J)^+ Σ w J^T r, restricted to the observable eigen-directions
// The kernel width follows the residuals (MAD) unless fixed, so it is wide while the clouds are
// far apart and tightens to the sensor noise as they meet. With per-point range noise (an
// amplitude noise model in DepthToCloud) each pair is weighted by its variance; the geometry
// (unweighted) Hessian still decides the degenerate directions and gives the information.
#include <algorithm>
#include <cmath>

#include "frontend/icp_hessian.h"
#include "frontend/icp_variants.h"

namespace tofslam::frontend {
namespace {

struct Correspondence {
  int source = 0;
  int target = 0;
  double residual = 0.0;  // metres (scaled to the median pair's noise with the noise weights)
  double scale = 1.0;     // sigma_median / sigma_pair with the noise weights, else 1
};

// The robust weight of residual r for kernel width c; none beyond `cutoff_widths` widths (0: no
// cutoff).
double Weight(RobustKernel kernel, double r, double c, double cutoff_widths) {
  const double a = std::abs(r);
  if (cutoff_widths > 0 && a > cutoff_widths * c) return 0.0;
  switch (kernel) {
    case RobustKernel::kNone:
      return 1.0;
    case RobustKernel::kHuber:
      return a <= c ? 1.0 : c / a;
    case RobustKernel::kTukey: {
      if (a >= c) return 0.0;
      const double u = 1.0 - (r / c) * (r / c);
      return u * u;
    }
  }
  return 1.0;
}

// H += w J J^T on the upper triangle (inlined: Eigen's rankUpdate is an out-of-line call per pair).
inline void AddOuterUpper(const Vector6d& J, double w, Matrix6d* H) {
  for (int c = 0; c < 6; ++c) {
    const double wj = w * J(c);
    for (int r = 0; r <= c; ++r) (*H)(r, c) += wj * J(r);
  }
}

// The point pairs of one iteration under the current estimate T: each selected source point with
// its associated target point, within the distance and normal-angle gates.
void Associate(const IcpProblem& pb, const Eigen::Isometry3d& T,
               std::vector<Correspondence>* corr) {
  const IcpConfig& cfg = *pb.config;
  const PointCloud& src = *pb.source;
  const PointCloud& tgt = pb.target->cloud();
  const bool use_normal_test = src.has_normals() && cfg.max_normal_angle_deg < 180.0;
  const float cos_max = static_cast<float>(std::cos(cfg.max_normal_angle_deg * M_PI / 180.0));
  const float max_d2 = static_cast<float>(cfg.max_correspondence_m * cfg.max_correspondence_m);
  const Eigen::Matrix3f R = T.linear().cast<float>();
  const Eigen::Vector3f t = T.translation().cast<float>();
  corr->clear();
  for (int i : pb.selected) {
    const Eigen::Vector3f q = R * src.points[i] + t;
    float d2 = 0;
    const int j = pb.Associate(q, &d2);
    if (j < 0 || d2 > max_d2) continue;
    const Eigen::Vector3f& n = tgt.normals[j];
    if (use_normal_test && n.dot(R * src.normals[i]) < cos_max) continue;
    corr->push_back({i, j, static_cast<double>(n.dot(q - tgt.points[j])), 1.0});
  }
}

// Noise weights: each pair's residual variance from both points' range noise projected on the
// normal (a range error moves a point by sigma * |cos incidence| across its surface); residuals
// are scaled to the median pair's noise.
void ApplyNoiseWeights(const PointCloud& src, const PointCloud& tgt, float floor2,
                       std::vector<Correspondence>* corr, std::vector<float>* var,
                       std::vector<float>* var_sorted) {
  var->clear();
  for (const auto& k : *corr) {
    const Eigen::Vector3f& p = src.points[k.source];
    const Eigen::Vector3f& qt = tgt.points[k.target];
    const float cs = std::abs(src.normals[k.source].dot(p)) / std::max(p.norm(), 1e-6f);
    const float ct = std::abs(tgt.normals[k.target].dot(qt)) / std::max(qt.norm(), 1e-6f);
    const float ss = src.range_sigma_m[k.source] * cs, st = tgt.range_sigma_m[k.target] * ct;
    var->push_back(ss * ss + st * st + floor2);
  }
  *var_sorted = *var;
  auto mid = var_sorted->begin() + var_sorted->size() / 2;
  std::nth_element(var_sorted->begin(), mid, var_sorted->end());
  const double ref = *mid;
  for (size_t m = 0; m < corr->size(); ++m) {
    (*corr)[m].scale = std::sqrt(ref / (*var)[m]);
    (*corr)[m].residual *= (*corr)[m].scale;
  }
}

// Kernel width: fixed, or 4.685 (Tukey) / 1.345 (Huber) robust sigmas, sigma = 1.4826 MAD.
double KernelWidth(const IcpConfig& cfg, const std::vector<Correspondence>& corr,
                   std::vector<double>* abs_r) {
  if (cfg.kernel_scale_m > 0) return cfg.kernel_scale_m;
  const double kernel_factor = cfg.kernel == RobustKernel::kHuber ? 1.345 : 4.685;
  abs_r->clear();
  for (const auto& k : corr) abs_r->push_back(std::abs(k.residual));
  auto mid = abs_r->begin() + abs_r->size() / 2;
  std::nth_element(abs_r->begin(), mid, abs_r->end());
  return kernel_factor * std::max(cfg.min_sigma_m, 1.4826 * *mid);
}

// The robustly weighted Gauss-Newton system of one iteration.
struct NormalEquations {
  Matrix6d H = Matrix6d::Zero();       // with the noise weights, if any (the step)
  Matrix6d H_geom = Matrix6d::Zero();  // without them, only with them (degeneracy, information)
  Vector6d b = Vector6d::Zero();
  double sum_w = 0, sum_wr2 = 0;  // robust weights; weighted squares of metre residuals
  double sum_r2_in = 0;           // squares of the inliers' metre residuals
  int inliers = 0;
};

void Accumulate(const IcpProblem& pb, const Eigen::Isometry3d& T,
                const std::vector<Correspondence>& corr, double c, bool noise_weights,
                std::vector<IcpRow>* rows, NormalEquations* ne) {
  const IcpConfig& cfg = *pb.config;
  const PointCloud& src = *pb.source;
  const PointCloud& tgt = pb.target->cloud();
  const Eigen::Matrix3d Rt = T.linear().transpose();
  const bool keep_rows = pb.guess_covariance && cfg.weak_direction_min_component > 0;
  rows->clear();
  for (const auto& k : corr) {
    const double w = Weight(cfg.kernel, k.residual, c, cfg.kernel_cutoff_widths);
    if (w <= 0) continue;
    const Eigen::Vector3d a = Rt * tgt.normals[k.target].cast<double>();
    const Eigen::Vector3d p = src.points[k.source].cast<double>();
    Vector6d J;
    J << a, p.cross(a);
    if (noise_weights) {
      AddOuterUpper(J, w, &ne->H_geom);
      J *= k.scale;
    }
    AddOuterUpper(J, w, &ne->H);
    ne->b += w * k.residual * J;
    if (keep_rows) rows->push_back({J, w, k.residual});
    const double r_m = k.residual / k.scale;  // metres
    ne->sum_w += w;
    ne->sum_wr2 += w * r_m * r_m;
    ne->sum_r2_in += r_m * r_m;
    ++ne->inliers;
  }
  ne->H = ne->H.selfadjointView<Eigen::Upper>();
  if (noise_weights) ne->H_geom = ne->H_geom.selfadjointView<Eigen::Upper>();
}

// The step in the observable directions (with the guess's covariance along the weak ones).
Vector6d Step(const IcpProblem& pb, const Eigen::Isometry3d& guess, const Eigen::Isometry3d& T,
              const NormalEquations& ne, bool noise_weights, const std::vector<IcpRow>& rows) {
  const IcpConfig& cfg = *pb.config;
  const HessianAnalysis geometry =
      AnalyzeHessian(noise_weights ? ne.H_geom : ne.H, ne.sum_w, pb.length_scale_m,
                     cfg.degenerate_eigenvalue_threshold);
  const DirectionMask observable = ObservableDirections(geometry, cfg.solve_eigenvalue_threshold);
  if (pb.guess_covariance) {
    const double sigma_m =
        std::max(std::sqrt(ne.sum_wr2 / std::max(1.0, ne.sum_w - 6.0)), cfg.min_residual_sigma_m);
    return SolveWithGuessPrior(ne.H, ne.b, geometry, observable, *pb.guess_covariance,
                               LogSE3(guess.inverse() * T), sigma_m,
                               cfg.weak_direction_noise_factor,
                               cfg.weak_direction_min_component > 0 ? &rows : nullptr,
                               cfg.weak_direction_min_component, cfg.weak_direction_min_points);
  }
  return noise_weights ? SolveInSubspace(ne.H, ne.b, geometry, observable)
                       : SolveObservable(geometry, ne.b, observable);
}

// Stops on a small step, a small error change (as in the paper) or a 2-cycle, which projective
// association can settle into between two pixel assignments.
struct ConvergenceTest {
  double prev_rmse = -1.0, prev2_rmse = -1.0;
  double last_step_t = 1e9, last_step_r = 1e9;

  // The reason to stop after this step, or nullptr to go on.
  const char* Update(const IcpConfig& cfg, const Vector6d& delta, double rmse) {
    last_step_t = delta.head<3>().norm();
    last_step_r = delta.tail<3>().norm();
    const bool small_step =
        last_step_t < cfg.min_step_translation_m && last_step_r < cfg.min_step_rotation_rad;
    const bool small_change =
        prev_rmse >= 0 && (std::abs(prev_rmse - rmse) < cfg.min_error_change_m ||
                           std::abs(prev_rmse - rmse) < cfg.min_relative_error_change * rmse);
    const bool cycle =
        prev2_rmse >= 0 && std::abs(prev2_rmse - rmse) < cfg.min_relative_error_change * rmse;
    prev2_rmse = prev_rmse;
    prev_rmse = rmse;
    if (small_step) return "small step";
    if (small_change) return "small error change";
    return cycle ? "2-cycle" : nullptr;
  }
};

IcpResult Failed(IcpResult res, const Eigen::Isometry3d& T, std::string reason) {
  res.converged = false;
  res.reason = std::move(reason);
  res.T_target_source = T;
  return res;
}

// The per-iteration buffers, reserved once per alignment.
struct IterationBuffers {
  explicit IterationBuffers(size_t n) {
    corr.reserve(n);
    abs_r.reserve(n);
  }
  std::vector<Correspondence> corr;
  std::vector<double> abs_r;
  std::vector<float> var, var_sorted;
  std::vector<IcpRow> rows;  // for the weak directions' data when the guess covariance is given
};

// IRLS on noisy data can keep stepping by a fraction of a millimetre: accept that at the
// iteration limit, but not a solution that is still moving.
void JudgeIterationLimit(const ConvergenceTest& convergence, IcpResult* res) {
  res->converged = convergence.last_step_t < 1e-3 && convergence.last_step_r < 1e-3;
  res->reason = "maximum iterations reached, last step " +
                std::to_string(convergence.last_step_t * 1000) + " mm";
}

// One Gauss-Newton iteration from *T: associate, weigh, step. Empty, or why the alignment fails.
std::string Iterate(const IcpProblem& pb, const Eigen::Isometry3d& guess, bool noise_weights,
                    IterationBuffers* b, NormalEquations* ne, Eigen::Isometry3d* T, Vector6d* delta,
                    IcpResult* res) {
  const IcpConfig& cfg = *pb.config;
  const float floor2 = static_cast<float>(cfg.min_residual_sigma_m * cfg.min_residual_sigma_m);
  Associate(pb, *T, &b->corr);
  if (noise_weights && !b->corr.empty())
    ApplyNoiseWeights(*pb.source, pb.target->cloud(), floor2, &b->corr, &b->var, &b->var_sorted);
  if (static_cast<int>(b->corr.size()) < cfg.min_correspondences) {
    res->num_inliers = static_cast<int>(b->corr.size());
    return "too few correspondences: " + std::to_string(b->corr.size()) + " < " +
           std::to_string(cfg.min_correspondences);
  }
  *ne = NormalEquations{};
  Accumulate(pb, *T, b->corr, KernelWidth(cfg, b->corr, &b->abs_r), noise_weights, &b->rows, ne);
  res->num_inliers = ne->inliers;
  if (ne->inliers < cfg.min_correspondences)
    return "too few inliers after the robust kernel: " + std::to_string(ne->inliers);
  res->rmse_m = std::sqrt(ne->sum_r2_in / ne->inliers);
  *delta = Step(pb, guess, *T, *ne, noise_weights, b->rows);
  if (!delta->allFinite()) return "non-finite Gauss-Newton step";
  *T = *T * ExpSE3(*delta);
  return {};
}

}  // namespace

IcpResult AlignPointToPlane(const IcpProblem& pb, const Eigen::Isometry3d& guess) {
  const IcpConfig& cfg = *pb.config;
  const bool noise_weights = cfg.weight_by_range_noise && pb.source->has_range_sigma() &&
                             pb.target->cloud().has_range_sigma();
  IcpResult res;
  res.T_target_source = guess;
  Eigen::Isometry3d T = guess;
  IterationBuffers b(pb.selected.size());
  NormalEquations ne;
  ConvergenceTest convergence;
  for (int it = 0; it < cfg.max_iterations; ++it) {
    res.iterations = it + 1;
    Vector6d delta;
    const std::string error = Iterate(pb, guess, noise_weights, &b, &ne, &T, &delta, &res);
    if (!error.empty()) return Failed(res, T, error);
    if (const char* why = convergence.Update(cfg, delta, res.rmse_m)) {
      res.converged = true;
      res.reason = why;
      break;
    }
  }
  if (!res.converged) JudgeIterationLimit(convergence, &res);
  res.T_target_source = Orthonormalized(T);
  // With noise weights, the degenerate directions and the information are those of the unweighted
  // problem: degeneracy is a property of the geometry, and the weighted estimate is at least as
  // accurate as the unweighted one (Gauss-Markov), so its information is a conservative bound that
  // keeps the estimators' calibration (icp_information_scale) valid.
  FillInformation(cfg, noise_weights ? ne.H_geom : ne.H, ne.sum_w, ne.sum_wr2, pb.length_scale_m,
                  1.0, &res);
  return res;
}

}  // namespace tofslam::frontend
