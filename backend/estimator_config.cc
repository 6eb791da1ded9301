#include "backend/estimator_config.h"

#include <cmath>

namespace tofslam::backend {
namespace {
bool Positive(double v) { return std::isfinite(v) && v > 0.0; }
}  // namespace

std::string RobustLossConfig::Validate(const std::string& prefix) const {
  if (!Positive(scale_sigma)) return prefix + ".scale_sigma: must be > 0";
  return "";
}

std::string RelocalizationConfig::Validate(const std::string& prefix) const {
  if (min_tags < 2) return prefix + ".min_tags: must be >= 2 (one tag: min_keyframes_single_tag)";
  if (min_keyframes_single_tag < 2) return prefix + ".min_keyframes_single_tag: must be >= 2";
  if (!Positive(agreement_m)) return prefix + ".agreement_m: must be > 0";
  if (!Positive(agreement_deg) || agreement_deg >= 180)
    return prefix + ".agreement_deg: must be in (0, 180)";
  if (!Positive(max_age_s)) return prefix + ".max_age_s: must be > 0";
  if (!Positive(single_tag_max_correction_m))
    return prefix + ".single_tag_max_correction_m: must be > 0";
  if (max_lost_keyframes < 0 || max_lost_keyframes > 1000)
    return prefix + ".max_lost_keyframes: must be in [0, 1000]";
  return "";
}

std::string WindowConfig::Validate() const {
  if (window_size < 2) return "window.window_size: must be >= 2";
  if (max_iterations < 1) return "window.max_iterations: must be >= 1";
  if (!Positive(max_solve_time_s)) return "window.max_solve_time_s: must be > 0";
  if (auto e = icp_loss.Validate("window.icp_loss"); !e.empty()) return e;
  if (auto e = landmark_loss.Validate("window.landmark_loss"); !e.empty()) return e;
  if (!Positive(tag_gate_chi2)) return "window.tag_gate_chi2: must be > 0";
  if (!Positive(range_bearing_gate_chi2)) return "window.range_bearing_gate_chi2: must be > 0";
  if (gate_reopen_after < 0) return "window.gate_reopen_after: must be >= 0";
  if (!Positive(planar_sigma_z_m)) return "window.planar_sigma_z_m: must be > 0";
  if (!Positive(planar_sigma_tilt_rad)) return "window.planar_sigma_tilt_rad: must be > 0";
  if (!Positive(first_pose_sigma_m)) return "window.first_pose_sigma_m: must be > 0";
  if (!Positive(first_pose_sigma_rad)) return "window.first_pose_sigma_rad: must be > 0";
  if (!Positive(landmark_init_sigma_m)) return "window.landmark_init_sigma_m: must be > 0";
  if (!Positive(landmark_init_sigma_rad)) return "window.landmark_init_sigma_rad: must be > 0";
  if (auto e = relocalization.Validate("window.relocalization"); !e.empty()) return e;
  return "";
}

std::string KalmanConfig::Validate() const {
  if (!Positive(tag_gate_chi2)) return "kf.tag_gate_chi2: must be > 0";
  if (!Positive(icp_gate_chi2)) return "kf.icp_gate_chi2: must be > 0";
  if (!Positive(range_bearing_gate_chi2)) return "kf.range_bearing_gate_chi2: must be > 0";
  if (gate_reopen_after < 0) return "kf.gate_reopen_after: must be >= 0";
  if (!Positive(initial_sigma_m)) return "kf.initial_sigma_m: must be > 0";
  if (!Positive(initial_sigma_rad)) return "kf.initial_sigma_rad: must be > 0";
  if (!Positive(min_information_eigenvalue)) return "kf.min_information_eigenvalue: must be > 0";
  if (auto e = relocalization.Validate("kf.relocalization"); !e.empty()) return e;
  return "";
}

}  // namespace tofslam::backend
