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
    YamlObject o = root.Child("odometry_consistency");
    frontend::OdometryConsistencyConfig& q = c->odometry_consistency;
    o.Get("enabled", &q.enabled);
    o.Get("min_information_ratio", &q.min_information_ratio);
    o.Get("false_alarm_probability", &q.false_alarm_probability);
    o.Get("inflation_factor", &q.inflation_factor);
    o.Get("max_encoder_gap_s", &q.max_encoder_gap_s);
    o.Get("max_guess_extrapolation_s", &q.max_guess_extrapolation_s);
    o.Finish();
    // An invalid value fails at its own line ("field: what").
    if (const std::string e = q.Validate(); !e.empty()) o.Fail(e.substr(0, e.find(':')), e.substr(e.find(':') + 2));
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
  root.Finish();
  const std::string err = c->Validate();
  if (!err.empty()) throw InputError(path, 0, err);
}

}  // namespace tofslam::pipeline
