// The field lists of the estimators' config structs (sensors/config_fields.h): the one place that
// names their YAML keys (`window:` and `kf:` sections), read by the strict loader, written into
// report.json and set by --set.
#pragma once

#include "backend/estimator_config.h"
#include "backend/global_keyframe_graph.h"
#include "sensors/config_fields.h"

namespace tofslam::backend {

inline constexpr EnumNames<RobustLoss> kRobustLossNames = {
    {"none", RobustLoss::kNone}, {"huber", RobustLoss::kHuber}, {"cauchy", RobustLoss::kCauchy}};
inline constexpr EnumNames<WindowConfig::LinearSolver> kLinearSolverNames = {
    {"sparse", WindowConfig::LinearSolver::kSparse}, {"dense", WindowConfig::LinearSolver::kDense}};

template <class V>
void VisitFields(V& v, RobustLossConfig& c) {
  v.Enum("type", c.type, kRobustLossNames);
  v.Field("scale_sigma", c.scale_sigma);
}

template <class V>
void VisitFields(V& v, RelocalizationConfig& c) {
  v.Field("enabled", c.enabled);
  v.Field("min_tags", c.min_tags);
  v.Field("min_keyframes_single_tag", c.min_keyframes_single_tag);
  v.Field("agreement_m", c.agreement_m);
  v.Field("agreement_deg", c.agreement_deg);
  v.Field("max_age_s", c.max_age_s);
  v.Field("single_tag_max_correction_m", c.single_tag_max_correction_m);
  v.Field("max_lost_keyframes", c.max_lost_keyframes);
}

template <class V>
void VisitFields(V& v, WindowConfig& c) {
  v.Field("window_size", c.window_size);
  v.Field("max_iterations", c.max_iterations);
  v.Field("max_solve_time_s", c.max_solve_time_s);
  v.Enum("linear_solver", c.linear_solver, kLinearSolverNames);
  v.Section("icp_loss", c.icp_loss);
  v.Section("landmark_loss", c.landmark_loss);
  v.Field("tag_gate_chi2", c.tag_gate_chi2);
  v.Field("range_bearing_gate_chi2", c.range_bearing_gate_chi2);
  v.Field("gate_reopen_after", c.gate_reopen_after);
  v.Field("planar_prior", c.planar_prior);
  v.Field("planar_sigma_z_m", c.planar_sigma_z_m);
  v.Field("planar_sigma_tilt_rad", c.planar_sigma_tilt_rad);
  v.Field("first_pose_sigma_m", c.first_pose_sigma_m);
  v.Field("first_pose_sigma_rad", c.first_pose_sigma_rad);
  v.Field("landmark_init_sigma_m", c.landmark_init_sigma_m);
  v.Field("landmark_init_sigma_rad", c.landmark_init_sigma_rad);
  v.Section("relocalization", c.relocalization);
  v.Field("estimate_odometry_calibration", c.estimate_odometry_calibration);
}

template <class V>
void VisitFields(V& v, KalmanConfig& c) {
  v.Field("tag_gate_chi2", c.tag_gate_chi2);
  v.Field("icp_gate_chi2", c.icp_gate_chi2);
  v.Field("range_bearing_gate_chi2", c.range_bearing_gate_chi2);
  v.Field("gate_reopen_after", c.gate_reopen_after);
  v.Field("initial_sigma_m", c.initial_sigma_m);
  v.Field("initial_sigma_rad", c.initial_sigma_rad);
  v.Field("min_information_eigenvalue", c.min_information_eigenvalue);
  v.Section("relocalization", c.relocalization);
}

template <class V>
void VisitFields(V& v, GlobalGraphConfig& c) {
  v.Field("switch_prior_sigma", c.switch_prior_sigma);
  v.Field("switch_off_below", c.switch_off_below);
  v.Field("max_iterations", c.max_iterations);
  v.Field("max_solve_time_s", c.max_solve_time_s);
  v.Field("landmark_outlier_rounds", c.landmark_outlier_rounds);
  v.Field("odometry_fault_variance_factor", c.odometry_fault_variance_factor);
}

// The estimator sections of a config file: `window:` and `kf:`.
template <class V>
void VisitEstimatorSections(V& v, EstimatorOptions& o) {
  v.Section("window", o.window);
  v.Section("kf", o.kf);
}

}  // namespace tofslam::backend
