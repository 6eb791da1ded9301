// IcpRegistration: validates the input, selects the source points, prepares the association and
// dispatches to the point-to-plane (default) or point-to-point (reference) variant.
#include "frontend/icp_registration.h"

#include <cmath>
#include <sstream>

#include "frontend/icp_hessian.h"
#include "frontend/icp_variants.h"

namespace tofslam::frontend {

std::string IcpConfig::Validate() const {
  std::ostringstream e;
  if (projective_window_px < 0 || projective_window_px > 5)
    e << "projective_window_px must be in [0, 5]; ";
  if (!(kernel_scale_m >= 0)) e << "kernel_scale_m must be >= 0; ";
  if (!(min_sigma_m > 0)) e << "min_sigma_m must be > 0; ";
  if (!(max_correspondence_m > 0) || !std::isfinite(max_correspondence_m))
    e << "max_correspondence_m must be > 0; ";
  if (!(max_normal_angle_deg > 0 && max_normal_angle_deg <= 180))
    e << "max_normal_angle_deg must be in (0, 180]; ";
  if (max_iterations < 1 || max_iterations > 1000) e << "max_iterations must be in [1, 1000]; ";
  if (!(min_step_translation_m >= 0) || !(min_step_rotation_rad >= 0) || !(min_error_change_m >= 0))
    e << "stop thresholds must be >= 0; ";
  if (select_points) e << selection.Validate();
  if (min_correspondences < 6) e << "min_correspondences must be >= 6; ";
  if (!(min_inlier_fraction >= 0 && min_inlier_fraction <= 1))
    e << "min_inlier_fraction must be in [0, 1]; ";
  if (!(degenerate_eigenvalue_threshold >= 0))
    e << "degenerate_eigenvalue_threshold must be >= 0; ";
  if (!(solve_eigenvalue_threshold >= 0)) e << "solve_eigenvalue_threshold must be >= 0; ";
  if (!(kernel_cutoff_widths >= 0)) e << "kernel_cutoff_widths must be >= 0; ";
  if (!(weak_direction_noise_factor > 0)) e << "weak_direction_noise_factor must be > 0; ";
  if (!(weak_direction_min_component >= 0)) e << "weak_direction_min_component must be >= 0; ";
  if (weak_direction_min_points < 0) e << "weak_direction_min_points must be >= 0; ";
  if (!(min_residual_sigma_m > 0)) e << "min_residual_sigma_m must be > 0; ";
  return e.str();
}

std::string ToString(IcpMethod m) {
  return m == IcpMethod::kPointToPlane ? "point_to_plane" : "point_to_point_svd";
}
std::string ToString(IcpAssociation a) {
  return a == IcpAssociation::kKdTree ? "kdtree" : "projective";
}
std::string ToString(RobustKernel k) {
  return k == RobustKernel::kNone ? "none" : k == RobustKernel::kHuber ? "huber" : "tukey";
}

IcpRegistration::IcpRegistration(const IcpConfig& config) : config_(config) {}

IcpTarget IcpRegistration::PrepareTarget(
    const PointCloud& target, const std::optional<CameraIntrinsics>& grid_intrinsics) const {
  const bool projective_possible = config_.association == IcpAssociation::kProjective &&
                                   grid_intrinsics.has_value() &&
                                   target.pixel_index.size() == target.points.size();
  return IcpTarget(target, !projective_possible, grid_intrinsics);
}

IcpResult IcpRegistration::Align(const PointCloud& source, const PointCloud& target,
                                 const Eigen::Isometry3d& T_target_source_guess) const {
  return Align(source, IcpTarget(target, true), T_target_source_guess);
}

IcpResult IcpRegistration::Align(const PointCloud& source, const IcpTarget& target,
                                 const Eigen::Isometry3d& guess) const {
  return AlignWith(source, target, guess, nullptr);
}

IcpResult IcpRegistration::Align(const PointCloud& source, const IcpTarget& target,
                                 const Eigen::Isometry3d& guess,
                                 const Matrix6d& guess_covariance) const {
  return AlignWith(source, target, guess, &guess_covariance);
}

IcpResult IcpRegistration::Align(const PointCloud& source, const std::vector<int>& selected,
                                 const IcpTarget& target, const Eigen::Isometry3d& guess) const {
  return AlignWith(source, target, guess, nullptr, &selected);
}

// A source normal that is not finite would poison the normal test: such points are skipped (the
// selection only returns finite points and normals).
std::vector<int> IcpRegistration::SelectSource(const PointCloud& source) const {
  if (config_.select_points) return SelectPoints(source, config_.selection);
  std::vector<int> selected;
  const bool n = source.has_normals();
  for (size_t i = 0; i < source.size(); ++i)
    if (source.points[i].allFinite() && (!n || source.normals[i].allFinite()))
      selected.push_back(static_cast<int>(i));
  return selected;
}

IcpResult IcpRegistration::AlignWith(const PointCloud& source, const IcpTarget& target,
                                     const Eigen::Isometry3d& guess,
                                     const Matrix6d* guess_covariance,
                                     const std::vector<int>* selected) const {
  IcpResult fail;
  fail.T_target_source = guess;
  auto failed = [&](const std::string& why) {
    fail.converged = false;
    fail.reason = why;
    return fail;
  };
  const std::string config_error = config_.Validate();
  if (!config_error.empty()) return failed("invalid IcpConfig: " + config_error);
  if (!guess.matrix().allFinite()) {
    fail.T_target_source = Eigen::Isometry3d::Identity();
    return failed("initial guess is not finite");
  }
  if ((guess.linear().transpose() * guess.linear() - Eigen::Matrix3d::Identity()).norm() > 1e-3 ||
      guess.linear().determinant() < 0)
    return failed("initial guess rotation is not a rotation");
  if (guess_covariance &&
      (!guess_covariance->allFinite() || guess_covariance->diagonal().minCoeff() < 0))
    return failed("guess covariance is not finite and non-negative");
  if (source.empty()) return failed("empty source cloud");
  if (target.empty()) return failed("empty target cloud");
  const bool plane = config_.method == IcpMethod::kPointToPlane;
  if (plane && !target.cloud().has_normals()) return failed("point-to-plane needs target normals");

  IcpProblem problem;
  problem.config = &config_;
  problem.source = &source;
  problem.target = &target;
  problem.guess_covariance = guess_covariance;
  problem.projective =
      config_.association == IcpAssociation::kProjective && target.has_projection();
  if (!problem.projective && !target.has_kdtree())
    return failed("target has neither a kd-tree nor a projection for the association");
  fail.association =
      ToString(problem.projective ? IcpAssociation::kProjective : IcpAssociation::kKdTree);
  problem.selected = selected ? *selected : SelectSource(source);
  if (selected) {  // only a caller's selection can be out of range
    for (int i : problem.selected)
      if (i < 0 || static_cast<size_t>(i) >= source.size())
        return failed("selected point " + std::to_string(i) + " is not in the source cloud");
  }
  fail.num_selected = static_cast<int>(problem.selected.size());
  if (static_cast<int>(problem.selected.size()) < config_.min_correspondences)
    return failed("too few finite source points: " + std::to_string(problem.selected.size()));
  double sum_r2 = 0;
  for (int i : problem.selected) sum_r2 += source.points[i].cast<double>().squaredNorm();
  problem.length_scale_m = std::sqrt(sum_r2 / problem.selected.size());

  IcpResult r = plane ? AlignPointToPlane(problem, guess) : AlignPointToPointSvd(problem, guess);
  r.association = fail.association;
  r.num_selected = fail.num_selected;
  if (!r.T_target_source.matrix().allFinite()) {
    r.T_target_source = guess;
    r.converged = false;
    r.reason = "non-finite pose";
  }
  if (r.converged && r.num_inliers < config_.min_inlier_fraction * r.num_selected) {
    r.converged = false;
    r.reason = "low overlap: " + std::to_string(r.num_inliers) + " inliers of " +
               std::to_string(r.num_selected) + " points";
  }
  return r;
}

void FillInformation(const IcpConfig& config, const Matrix6d& H, double sum_weights,
                     double sum_weighted_r2, double length_scale_m, double dof_per_residual,
                     IcpResult* result) {
  const HessianAnalysis a =
      AnalyzeHessian(H, sum_weights, length_scale_m, config.degenerate_eigenvalue_threshold);
  result->hessian_eigenvalues = a.eigenvalues;
  result->degenerate_directions = a.degenerate_directions;
  // Residual variance (per scalar residual) with a floor: a noise-free synthetic pair must not
  // claim infinite information.
  const double n_res = std::max(1.0, sum_weights * dof_per_residual - 6.0);
  const double sigma2 =
      std::max(sum_weighted_r2 / n_res, config.min_residual_sigma_m * config.min_residual_sigma_m);
  result->information = 0.5 * (H + H.transpose()) / sigma2;
}

}  // namespace tofslam::frontend
