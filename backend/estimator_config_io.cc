#include "backend/estimator_config_io.h"

#include "sensors/input_error.h"

namespace tofslam::backend {
namespace {

void ReadLoss(YamlObject& parent, const std::string& key, RobustLossConfig* loss) {
  if (!parent.Has(key)) return;
  YamlObject o = parent.Child(key);
  o.Get("type", &loss->type);
  o.Get("scale_sigma", &loss->scale_sigma);
  o.Finish();
}

// `relocalization:` inside `window:` or `kf:`; an invalid value fails at its own line.
void ReadRelocalization(YamlObject& parent, const std::string& prefix, RelocalizationConfig* c) {
  if (!parent.Has("relocalization")) {
    parent.MarkUsed("relocalization");
    return;
  }
  YamlObject o = parent.Child("relocalization");
  o.Get("enabled", &c->enabled);
  o.Get("min_tags", &c->min_tags);
  o.Get("min_keyframes_single_tag", &c->min_keyframes_single_tag);
  o.Get("agreement_m", &c->agreement_m);
  o.Get("agreement_deg", &c->agreement_deg);
  o.Get("max_age_s", &c->max_age_s);
  o.Get("single_tag_max_correction_m", &c->single_tag_max_correction_m);
  o.Get("max_lost_keyframes", &c->max_lost_keyframes);
  o.Finish();
  const std::string e = c->Validate(prefix);
  if (e.empty()) return;
  const std::string field = e.substr(prefix.size() + 1, e.find(':') - prefix.size() - 1);
  o.Fail(field, e.substr(e.find(':') + 2));
}

}  // namespace

void ReadEstimatorSections(YamlObject& root, EstimatorOptions* options) {
  if (root.Has("window")) {
    YamlObject w = root.Child("window");
    WindowConfig& c = options->window;
    w.Get("window_size", &c.window_size);
    w.Get("max_iterations", &c.max_iterations);
    w.Get("max_solve_time_s", &c.max_solve_time_s);
    w.Get("linear_solver", &c.linear_solver);
    ReadLoss(w, "icp_loss", &c.icp_loss);
    ReadLoss(w, "landmark_loss", &c.landmark_loss);
    w.Get("tag_gate_chi2", &c.tag_gate_chi2);
    w.Get("range_bearing_gate_chi2", &c.range_bearing_gate_chi2);
    w.Get("gate_reopen_after", &c.gate_reopen_after);
    w.Get("planar_prior", &c.planar_prior);
    w.Get("planar_sigma_z_m", &c.planar_sigma_z_m);
    w.Get("planar_sigma_tilt_rad", &c.planar_sigma_tilt_rad);
    w.Get("first_pose_sigma_m", &c.first_pose_sigma_m);
    w.Get("first_pose_sigma_rad", &c.first_pose_sigma_rad);
    w.Get("landmark_init_sigma_m", &c.landmark_init_sigma_m);
    w.Get("landmark_init_sigma_rad", &c.landmark_init_sigma_rad);
    ReadRelocalization(w, "window.relocalization", &c.relocalization);
    w.Finish();
    if (auto e = c.Validate(); !e.empty()) throw InputError(root.file(), root.LineOf("window"), e);
  }
  if (root.Has("kf")) {
    YamlObject k = root.Child("kf");
    KalmanConfig& c = options->kf;
    k.Get("tag_gate_chi2", &c.tag_gate_chi2);
    k.Get("icp_gate_chi2", &c.icp_gate_chi2);
    k.Get("range_bearing_gate_chi2", &c.range_bearing_gate_chi2);
    k.Get("gate_reopen_after", &c.gate_reopen_after);
    k.Get("initial_sigma_m", &c.initial_sigma_m);
    k.Get("initial_sigma_rad", &c.initial_sigma_rad);
    k.Get("min_information_eigenvalue", &c.min_information_eigenvalue);
    ReadRelocalization(k, "kf.relocalization", &c.relocalization);
    k.Finish();
    if (auto e = c.Validate(); !e.empty()) throw InputError(root.file(), root.LineOf("kf"), e);
  }
}

void LoadEstimatorConfig(const std::string& yaml_path, EstimatorOptions* options) {
  YamlObject root(LoadYamlFile(yaml_path), yaml_path);
  ReadEstimatorSections(root, options);
  root.Finish();
}

}  // namespace tofslam::backend
