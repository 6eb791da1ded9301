// YAML loader for the estimator configuration. Keys mirror the structs (backend/estimator_config.h):
//   window: {window_size, max_iterations, max_solve_time_s, linear_solver, icp_loss: {type,
//            scale_sigma}, landmark_loss: {...}, tag_gate_chi2,
//            range_bearing_gate_chi2, gate_reopen_after, planar_prior, planar_sigma_z_m,
//            planar_sigma_tilt_rad, first_pose_sigma_m, first_pose_sigma_rad,
//            landmark_init_sigma_m, landmark_init_sigma_rad, relocalization}
//   kf:     {tag_gate_chi2, icp_gate_chi2, range_bearing_gate_chi2, gate_reopen_after,
//            initial_sigma_m, initial_sigma_rad, min_information_eigenvalue, relocalization}
//   relocalization: {enabled, min_tags, min_keyframes_single_tag, agreement_m, agreement_deg,
//                    max_age_s, single_tag_max_correction_m,
//                    max_lost_keyframes (window only)}
// A missing key keeps the default; an unknown key or an invalid value is an InputError naming
// file:line and the field.
#pragma once

#include <string>

#include "backend/estimator.h"
#include "sensors/yaml_fields.h"

namespace tofslam::backend {

// A file holding only `window:` and `kf:` sections.
void LoadEstimatorConfig(const std::string& yaml_path, EstimatorOptions* options);

// Reads the `window:` and `kf:` sections of `root` when present (the pipeline's configuration
// file embeds them), validating each; the caller still calls root.Finish().
void ReadEstimatorSections(YamlObject& root, EstimatorOptions* options);

}  // namespace tofslam::backend
