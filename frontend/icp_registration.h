// ICP between two depth clouds (the original's relative localization, section 3.2):
// point-to-plane Gauss-Newton with a robust kernel (default) or the original point-to-point SVD
// (eqs. 7-13, reference mode), kd-tree or projective association, and an information matrix from
// the final Hessian that exposes the directions the geometry does not constrain.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "frontend/icp_target.h"
#include "frontend/point_selection.h"
#include "sensors/geometry.h"
#include "sensors/point_cloud.h"

namespace tofslam::frontend {

enum class IcpMethod { kPointToPlane, kPointToPointSvd };
enum class IcpAssociation { kKdTree, kProjective };
enum class RobustKernel { kNone, kHuber, kTukey };

struct IcpConfig {
  IcpMethod method = IcpMethod::kPointToPlane;
  // Projective needs an organized target with grid intrinsics (IcpTarget); without them the
  // kd-tree is used (IcpResult::association says which). Projective won the benchmarks (faster at
  // equal accuracy, see bench/icp_bench.cc).
  IcpAssociation association = IcpAssociation::kProjective;
  int projective_window_px = 1;  // search radius around the projected pixel
  // Huber won over Tukey on the 64x48 bench (docs/experiments.md, "ICP robust kernel").
  RobustKernel kernel = RobustKernel::kHuber;
  double kernel_scale_m = 0.0;  // > 0: fixed kernel width; 0: adaptive from the residuals' MAD
  // Point-to-plane: pairs whose residual is beyond this many kernel widths get no weight (0: no
  // cutoff). Huber's weight c/|r| never reaches zero, so pairs across a depth step (a door recess
  // seen from a guess a few mm off along the wall) tilt the solution (docs/experiments.md, "ICP
  // gross-outlier cutoff"). It narrows the basin (a corridor's end face is an outlier until the
  // along-corridor offset is solved): 0 here, set where the guess is close (TrackingIcpConfig).
  double kernel_cutoff_widths = 0.0;
  double min_sigma_m = 0.003;          // floor of the adaptive residual sigma (sensor noise)
  double max_correspondence_m = 0.25;  // pairs further apart are not associated
  double max_normal_angle_deg = 45.0;  // pairs whose normals differ more are not associated
  int max_iterations = 30;
  // Stop when the step is below both (the GN increment) or the RMSE changes less than this.
  double min_step_translation_m = 1e-4;
  double min_step_rotation_rad = 1e-4;
  double min_error_change_m = 1e-5;
  double min_relative_error_change = 1e-3;  // |ΔRMSE| / RMSE (projective association can 2-cycle)
  bool select_points = true;  // normal-space sampling of the source (point_selection.h)
  PointSelectionConfig selection;
  int min_correspondences = 30;
  double min_inlier_fraction = 0.25;  // inliers / selected source points at the end
  // Directions whose eigenvalue of the normalized Hessian (per point, rotation scaled by the
  // source's RMS range so both parts are in metres) is below this are reported as degenerate in
  // IcpResult::degenerate_directions; below solve_eigenvalue_threshold they are also not updated
  // by the Gauss-Newton step (they stay at the guess instead of following noise).
  double degenerate_eigenvalue_threshold = 0.002;
  double solve_eigenvalue_threshold = 0.002;
  // When the caller passes the guess's covariance to Align, the directions below
  // solve_eigenvalue_threshold are solved by the MAP step of the data and the guess as a prior
  // (icp_hessian.h, SolveWithGuessPrior), the data's residual sigma multiplied by this factor:
  // ICP residuals are correlated, and on the box-scene pairs the spread along the weakest
  // direction is 2-3x what the Hessian predicts.
  double weak_direction_noise_factor = 3.0;
  // > 0: along a weak direction only the points whose row has at least this component along it
  // count as data (the normal's component along a translation: noise tilts a flat wall's normals
  // by a few degrees, a pillar's side face is a real constraint), and only when there are at least
  // weak_direction_min_points of them. Off by default: it stops the slide along a single wall but
  // costs the box-scene pairs what the guess covariance gained (docs/experiments.md, "ICP weak
  // directions").
  double weak_direction_min_component = 0.0;
  int weak_direction_min_points = 20;
  double min_residual_sigma_m = 0.001;  // floor of the residual sigma used for the information
  // Weigh each pair by its noise when both clouds carry PointCloud::range_sigma_m (DepthToCloud
  // with an amplitude image): 1 / ((sigma_s cos_s)^2 + (sigma_t cos_t)^2 + min_residual_sigma^2).
  bool weight_by_range_noise = true;

  std::string Validate() const;
};

struct IcpResult {
  Eigen::Isometry3d T_target_source = Eigen::Isometry3d::Identity();
  bool converged = false;
  std::string reason;  // why it stopped / why it failed
  int iterations = 0;
  int num_selected = 0;  // source points used
  int num_inliers = 0;   // correspondences with non-zero robust weight at the end
  double rmse_m = 0.0;   // of the inlier residuals at the end
  // H / sigma^2 at the end, tangent order [δp, δθ] (sensors/geometry.h), right perturbation of
  // T_target_source (T = T̂ Exp(δ)); sigma^2 the weighted residual variance. Note: ICP residuals
  // are correlated, so this is optimistic; the estimator may scale it.
  Matrix6d information = Matrix6d::Zero();
  // Unit 6-vectors (same tangent order) along which the geometry gives (almost) no constraint.
  std::vector<Vector6d> degenerate_directions;
  Vector6d hessian_eigenvalues = Vector6d::Zero();  // of the normalized Hessian, ascending
  std::string association;                          // "kdtree" or "projective"

  // Inliers over the selected source points (0 when none was selected).
  double inlier_fraction() const {
    return num_selected > 0 ? static_cast<double>(num_inliers) / num_selected : 0.0;
  }
};

class IcpRegistration {
 public:
  explicit IcpRegistration(const IcpConfig& config);
  const IcpConfig& config() const { return config_; }

  // Prepares a target once (kd-tree when the association may need it; pixel lookup when
  // grid_intrinsics are given and the cloud is organized), reusable for several sources.
  IcpTarget PrepareTarget(
      const PointCloud& target,
      const std::optional<CameraIntrinsics>& grid_intrinsics = std::nullopt) const;

  // T_target_source maps source points into the target frame; the guess comes from the caller
  // (odometry). Never throws on bad data: converged = false with a reason.
  IcpResult Align(const PointCloud& source, const IcpTarget& target,
                  const Eigen::Isometry3d& T_target_source_guess) const;
  IcpResult Align(const PointCloud& source, const PointCloud& target,
                  const Eigen::Isometry3d& T_target_source_guess) const;
  // The same, with the guess's covariance (tangent order [δp, δθ], right perturbation; metres and
  // radians; point-to-plane only): the weak directions then follow the data where it pins them
  // better than the guess, instead of always staying at the guess. On views of a single wall it can
  // slide along the wall (docs/experiments.md, "ICP weak directions"), so odometry that is good
  // where the geometry is weak (wheels along a corridor wall) should not pass it: the SLAM pipeline
  // does not.
  IcpResult Align(const PointCloud& source, const IcpTarget& target,
                  const Eigen::Isometry3d& T_target_source_guess,
                  const Matrix6d& guess_covariance) const;

  // The source points Align registers (config.selection, or every finite point): depends on the
  // source alone, so a caller may compute it ahead (slam_offline --threads 2) and pass it to the
  // Align below, which then gives the same result as Align(source, target, guess).
  std::vector<int> SelectSource(const PointCloud& source) const;
  IcpResult Align(const PointCloud& source, const std::vector<int>& selected,
                  const IcpTarget& target, const Eigen::Isometry3d& T_target_source_guess) const;

 private:
  IcpResult AlignWith(const PointCloud& source, const IcpTarget& target,
                      const Eigen::Isometry3d& T_target_source_guess,
                      const Matrix6d* guess_covariance,
                      const std::vector<int>* selected = nullptr) const;
  IcpConfig config_;
};

std::string ToString(IcpMethod m);
std::string ToString(IcpAssociation a);
std::string ToString(RobustKernel k);

}  // namespace tofslam::frontend
