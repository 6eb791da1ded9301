#include "apps/pipeline/pipeline_config.h"

#include "backend/estimator_config_io.h"
#include "sensors/input_error.h"
#include "sensors/yaml_fields.h"

namespace tofslam::pipeline {

std::string PipelineConfig::Validate() const {
  if (mode != "window" && mode != "kf" && mode != "odometry" && mode != "icp") {
    return "mode must be window, kf, odometry or icp (got '" + mode + "')";
  }
  std::string e = KeyframeFrontendConfig::Validate();
  if (!e.empty()) return e;
  e = map.Validate();
  if (!e.empty()) return "map: " + e;
  e = estimator.window.Validate();
  if (!e.empty()) return e;
  e = loop_closure.Validate();
  if (!e.empty()) return "loop_closure." + e;
  e = estimator.kf.Validate();
  if (!e.empty()) return e;
  return "";
}

namespace {

template <typename Enum>
void GetEnum(YamlObject& o, const std::string& key, Enum* value,
             const std::vector<std::pair<std::string, Enum>>& names) {
  if (!o.Has(key)) {
    o.MarkUsed(key);
    return;
  }
  std::string s;
  o.Get(key, &s);
  std::string known;
  for (const auto& [n, v] : names) {
    if (n == s) {
      *value = v;
      return;
    }
    known += (known.empty() ? "" : ", ") + n;
  }
  o.Fail(key, "expected one of " + known + ", got '" + s + "'");
}

// The `loop_closure` section; a bad value is reported at its own line.
void ReadLoopClosure(YamlObject& root, LoopClosingConfig* c) {
  if (!root.Has("loop_closure")) {
    root.MarkUsed("loop_closure");
    return;
  }
  YamlObject l = root.Child("loop_closure");
  frontend::LoopClosureConfig& d = c->detector;
  l.Get("enabled", &d.enabled);
  l.Get("min_keyframe_separation", &d.min_keyframe_separation);
  l.Get("min_travel_m", &d.min_travel_m);
  l.Get("drift_floor_m", &d.drift_floor_m);
  l.Get("drift_m_per_m", &d.drift_m_per_m);
  l.Get("drift_floor_rad", &d.drift_floor_rad);
  l.Get("drift_rad_per_m", &d.drift_rad_per_m);
  l.Get("max_search_radius_m", &d.max_search_radius_m);
  l.Get("min_search_overlap", &d.min_search_overlap);
  l.Get("max_candidates", &d.max_candidates);
  l.Get("sample_points", &d.sample_points);
  l.Get("stage_max_correspondence_m", &d.stage_max_correspondence_m);
  l.Get("stage_max_iterations", &d.stage_max_iterations);
  l.Get("yaw_step_deg", &d.yaw_step_deg);
  l.Get("yaw_steps", &d.yaw_steps);
  l.Get("min_overlap", &d.min_overlap);
  l.Get("overlap_tolerance_m", &d.overlap_tolerance_m);
  l.Get("min_inlier_fraction", &d.min_inlier_fraction);
  l.Get("max_rmse_m", &d.max_rmse_m);
  l.Get("min_hessian_eigenvalue", &d.min_hessian_eigenvalue);
  l.Get("min_constrained_directions", &d.min_constrained_directions);
  l.Get("max_prediction_bounds", &d.max_prediction_bounds);
  l.Get("inject_false_loop_at_keyframe", &c->inject_false_loop_at_keyframe);
  l.Get("inject_false_loop_gap", &c->inject_false_loop_gap);
  YamlObject g = l.Child("graph");
  g.Get("switch_prior_sigma", &c->graph.switch_prior_sigma);
  g.Get("switch_off_below", &c->graph.switch_off_below);
  g.Get("max_iterations", &c->graph.max_iterations);
  g.Get("max_solve_time_s", &c->graph.max_solve_time_s);
  g.Get("landmark_outlier_rounds", &c->graph.landmark_outlier_rounds);
  g.Finish();
  l.Finish();
  const std::string e = c->Validate();
  if (e.empty()) return;
  // "field: problem" or "graph.field: problem": point at the field's own line.
  const std::string field = e.substr(0, e.find(':'));
  int line = root.LineOf("loop_closure");
  if (field.rfind("graph.", 0) == 0) {
    if (g.Has(field.substr(6))) line = g.LineOf(field.substr(6));
  } else if (l.Has(field)) {
    line = l.LineOf(field);
  }
  throw InputError(root.file(), line, "loop_closure." + e);
}

}  // namespace

void LoadPipelineConfig(const std::string& path, PipelineConfig* c) {
  YamlObject root(LoadYamlFile(path), path);
  root.Get("mode", &c->mode);
  {
    YamlObject k = root.Child("keyframes");
    k.Get("min_translation_m", &c->keyframes.min_translation_m);
    k.Get("min_rotation_deg", &c->keyframes.min_rotation_deg);
    k.Get("max_interval_s", &c->keyframes.max_interval_s);
    k.Finish();
  }
  root.Get("use_odometry", &c->use_odometry);
  root.Get("use_icp", &c->use_icp);
  root.Get("use_landmarks", &c->use_landmarks);
  root.Get("icp_max_width_px", &c->icp_max_width_px);
  root.Get("icp_min_inlier_fraction", &c->icp_min_inlier_fraction);
  root.Get("icp_information_scale", &c->icp_information_scale);
  root.Get("icp_max_deviation_m", &c->icp_max_deviation_m);
  root.Get("icp_min_sigma_m", &c->icp_min_sigma_m);
  root.Get("icp_min_sigma_rad", &c->icp_min_sigma_rad);
  root.Get("landmark_extrinsic_sigma_rad", &c->landmark_extrinsic_sigma_rad);
  root.Get("landmark_extrinsic_sigma_m", &c->landmark_extrinsic_sigma_m);
  root.Get("icp_max_deviation_deg", &c->icp_max_deviation_deg);
  root.Get("build_map", &c->build_map);
  root.Get("colorize", &c->colorize);
  root.Get("map_max_width_px", &c->map_max_width_px);
  root.Get("initial_pose_from_groundtruth", &c->initial_pose_from_groundtruth);
  root.Get("final_batch", &c->final_batch);
  GetEnum(root, "tag_detection", &c->tag_detection,
          {{"predicted", frontend::TagDetectionPolicy::kPredicted},
           {"always", frontend::TagDetectionPolicy::kAlways}});
  root.Get("tag_blind_interval_s", &c->tag_blind_interval_s);
  root.Get("tag_view_margin", &c->tag_view_margin);
  root.Get("tag_max_range_m", &c->tag_max_range_m);
  {
    YamlObject w = root.Child("wheel_odometry");
    frontend::WheelOdometryConfig& q = c->wheel_odometry;
    w.Get("steering_offset_sigma_rad", &q.steering_offset_sigma_rad);
    w.Get("scale_sigma", &q.scale_sigma);
    w.Get("differential_scale_sigma", &q.differential_scale_sigma);
    w.Get("sigma_z_m", &q.sigma_z_m);
    w.Get("sigma_roll_pitch_rad", &q.sigma_roll_pitch_rad);
    w.Finish();
  }
  {
    YamlObject t = root.Child("tags");
    t.Get("family", &c->tags.family);
    t.Get("decimate", &c->tags.decimate);
    t.Get("sigma_px", &c->tags.sigma_px);
    t.Get("refine_edges", &c->tags.refine_edges);
    t.Finish();
  }
  {
    YamlObject d = root.Child("icp_cloud");
    frontend::DepthToCloudConfig& q = c->icp_cloud;
    d.Get("flying_pixel_window_px", &q.flying_pixel_window_px);
    d.Get("flying_pixel_max_jump_m", &q.flying_pixel_max_jump_m);
    d.Get("flying_pixel_jump_per_m", &q.flying_pixel_jump_per_m);
    d.Get("amplitude_threshold", &q.amplitude_threshold);
    d.Get("min_range_m", &q.min_range_m);
    d.Get("max_range_m", &q.max_range_m);
    d.Get("normal_step_px", &q.normal_step_px);
    d.Get("normal_window_px", &q.normal_window_px);
    d.Get("line_of_sight_normals", &q.line_of_sight_normals);
    d.Get("project_to_local_plane", &q.project_to_local_plane);
    d.Get("noise_sigma_at_ref_m", &q.noise_sigma_at_ref_m);
    d.Get("noise_ref_amplitude", &q.noise_ref_amplitude);
    d.Get("noise_amplitude_exponent", &q.noise_amplitude_exponent);
    d.Get("max_noise_sigma_m", &q.max_noise_sigma_m);
    d.Get("decimation", &q.decimation);
    d.Get("depth_is_radial", &q.depth_is_radial);
    d.Finish();
  }
  {
    YamlObject i = root.Child("icp");
    frontend::IcpConfig& q = c->icp;
    GetEnum(i, "method", &q.method,
            {{"point_to_plane", frontend::IcpMethod::kPointToPlane},
             {"point_to_point_svd", frontend::IcpMethod::kPointToPointSvd}});
    GetEnum(i, "association", &q.association,
            {{"projective", frontend::IcpAssociation::kProjective},
             {"kdtree", frontend::IcpAssociation::kKdTree}});
    GetEnum(i, "kernel", &q.kernel,
            {{"none", frontend::RobustKernel::kNone},
             {"huber", frontend::RobustKernel::kHuber},
             {"tukey", frontend::RobustKernel::kTukey}});
    i.Get("projective_window_px", &q.projective_window_px);
    i.Get("kernel_scale_m", &q.kernel_scale_m);
    i.Get("min_sigma_m", &q.min_sigma_m);
    i.Get("max_correspondence_m", &q.max_correspondence_m);
    i.Get("max_normal_angle_deg", &q.max_normal_angle_deg);
    i.Get("max_iterations", &q.max_iterations);
    i.Get("min_error_change_m", &q.min_error_change_m);
    i.Get("select_points", &q.select_points);
    i.Get("point_budget", &q.selection.budget);
    GetEnum(i, "point_selection", &q.selection.method,
            {{"smooth", frontend::PointSelectionMethod::kNormalSpaceSmooth},
             {"buckets", frontend::PointSelectionMethod::kNormalSpaceBuckets}});
    i.Get("min_correspondences", &q.min_correspondences);
    i.Get("min_inlier_fraction", &q.min_inlier_fraction);
    i.Get("degenerate_eigenvalue_threshold", &q.degenerate_eigenvalue_threshold);
    i.Get("solve_eigenvalue_threshold", &q.solve_eigenvalue_threshold);
    i.Get("weight_by_range_noise", &q.weight_by_range_noise);
    i.Finish();
  }
  {
    YamlObject m = root.Child("map");
    map::VoxelMapConfig& q = c->map;
    m.Get("resolution_m", &q.resolution_m);
    m.Get("max_range_m", &q.max_range_m);
    m.Get("prob_hit", &q.prob_hit);
    m.Get("prob_miss", &q.prob_miss);
    m.Get("clamp_min", &q.clamp_min);
    m.Get("clamp_max", &q.clamp_max);
    m.Get("discretize", &q.discretize);
    m.Finish();
  }
  backend::ReadEstimatorSections(root, &c->estimator);
  ReadLoopClosure(root, &c->loop_closure);
  root.Finish();
  const std::string err = c->Validate();
  if (!err.empty()) throw InputError(path, 0, err);
}

}  // namespace tofslam::pipeline
