// The field lists of the frontend's config structs (sensors/config_fields.h): the one place that
// names their YAML keys, read by the strict loader, written into report.json and set by --set.
#pragma once

#include "frontend/appearance_index.h"
#include "frontend/keyframe_frontend.h"
#include "frontend/loop_closure_detector.h"
#include "sensors/config_fields.h"

namespace tofslam::frontend {

template <class V>
void VisitFields(V& v, KeyframePolicy& c) {
  v.Field("min_translation_m", c.min_translation_m);
  v.Field("min_rotation_deg", c.min_rotation_deg);
  v.Field("max_interval_s", c.max_interval_s);
}

template <class V>
void VisitFields(V& v, WheelOdometryConfig& c) {
  v.Field("sigma_z_m", c.sigma_z_m);
  v.Field("sigma_roll_pitch_rad", c.sigma_roll_pitch_rad);
  v.Field("sigma_floor_xy_m", c.sigma_floor_xy_m);
  v.Field("sigma_floor_yaw_rad", c.sigma_floor_yaw_rad);
  v.Field("steering_offset_sigma_rad", c.steering_offset_sigma_rad);
  v.Field("scale_sigma", c.scale_sigma);
  v.Field("differential_scale_sigma", c.differential_scale_sigma);
}

template <class V>
void VisitFields(V& v, PoseOdometryConfig& c) {
  v.Field("translation_noise_m_per_sqrt_m", c.translation_noise_m_per_sqrt_m);
  v.Field("rotation_noise_rad_per_sqrt_m", c.rotation_noise_rad_per_sqrt_m);
  v.Field("rotation_noise_rad_per_sqrt_rad", c.rotation_noise_rad_per_sqrt_rad);
  v.Field("planar", c.planar);
  v.Field("sigma_z_m", c.sigma_z_m);
  v.Field("sigma_roll_pitch_rad", c.sigma_roll_pitch_rad);
  v.Field("sigma_floor_m", c.sigma_floor_m);
  v.Field("sigma_floor_rad", c.sigma_floor_rad);
}

template <class V>
void VisitFields(V& v, DepthToCloudConfig& c) {
  v.Field("flying_pixel_window_px", c.flying_pixel_window_px);
  v.Field("flying_pixel_max_jump_m", c.flying_pixel_max_jump_m);
  v.Field("flying_pixel_jump_per_m", c.flying_pixel_jump_per_m);
  v.Field("flying_pixel_next_to_no_return", c.flying_pixel_next_to_no_return);
  v.Field("amplitude_threshold", c.amplitude_threshold);
  v.Field("min_range_m", c.min_range_m);
  v.Field("max_range_m", c.max_range_m);
  v.Field("normal_window_px", c.normal_window_px);
  v.Field("normal_step_px", c.normal_step_px);
  v.Field("line_of_sight_normals", c.line_of_sight_normals);
  v.Field("project_to_local_plane", c.project_to_local_plane);
  v.Field("max_surface_variation", c.max_surface_variation);
  v.Field("noise_sigma_at_ref_m", c.noise_sigma_at_ref_m);
  v.Field("noise_ref_amplitude", c.noise_ref_amplitude);
  v.Field("noise_amplitude_exponent", c.noise_amplitude_exponent);
  v.Field("max_noise_sigma_m", c.max_noise_sigma_m);
  v.Field("decimation", c.decimation);
  v.Field("depth_is_radial", c.depth_is_radial);
}

inline constexpr EnumNames<IcpMethod> kIcpMethodNames = {
    {"point_to_plane", IcpMethod::kPointToPlane},
    {"point_to_point_svd", IcpMethod::kPointToPointSvd}};
inline constexpr EnumNames<IcpAssociation> kIcpAssociationNames = {
    {"projective", IcpAssociation::kProjective}, {"kdtree", IcpAssociation::kKdTree}};
inline constexpr EnumNames<RobustKernel> kRobustKernelNames = {{"none", RobustKernel::kNone},
                                                               {"huber", RobustKernel::kHuber},
                                                               {"tukey", RobustKernel::kTukey}};
inline constexpr EnumNames<PointSelectionMethod> kPointSelectionNames = {
    {"smooth", PointSelectionMethod::kNormalSpaceSmooth},
    {"buckets", PointSelectionMethod::kNormalSpaceBuckets}};
inline constexpr EnumNames<OdometrySource> kOdometrySourceNames = {
    {"auto", OdometrySource::kAuto},
    {"ticks", OdometrySource::kTicks},
    {"poses", OdometrySource::kPoses}};

inline constexpr EnumNames<TagDetectionPolicy> kTagDetectionNames = {
    {"predicted", TagDetectionPolicy::kPredicted}, {"always", TagDetectionPolicy::kAlways}};

template <class V>
void VisitFields(V& v, IcpConfig& c) {
  v.Enum("method", c.method, kIcpMethodNames);
  v.Enum("association", c.association, kIcpAssociationNames);
  v.Field("projective_window_px", c.projective_window_px);
  v.Enum("kernel", c.kernel, kRobustKernelNames);
  v.Field("kernel_cutoff_widths", c.kernel_cutoff_widths);
  v.Field("kernel_scale_m", c.kernel_scale_m);
  v.Field("min_sigma_m", c.min_sigma_m);
  v.Field("max_correspondence_m", c.max_correspondence_m);
  v.Field("max_normal_angle_deg", c.max_normal_angle_deg);
  v.Field("max_iterations", c.max_iterations);
  v.Field("min_step_translation_m", c.min_step_translation_m);
  v.Field("min_step_rotation_rad", c.min_step_rotation_rad);
  v.Field("min_error_change_m", c.min_error_change_m);
  v.Field("min_relative_error_change", c.min_relative_error_change);
  v.Field("select_points", c.select_points);
  v.Enum("point_selection", c.selection.method, kPointSelectionNames);
  v.Field("point_budget", c.selection.budget);
  v.Field("point_selection_bins_per_axis", c.selection.bins_per_axis);
  v.Field("point_selection_seed", c.selection.seed);
  v.Field("min_correspondences", c.min_correspondences);
  v.Field("min_inlier_fraction", c.min_inlier_fraction);
  v.Field("degenerate_eigenvalue_threshold", c.degenerate_eigenvalue_threshold);
  v.Field("solve_eigenvalue_threshold", c.solve_eigenvalue_threshold);
  v.Field("weak_direction_noise_factor", c.weak_direction_noise_factor);
  v.Field("weak_direction_min_component", c.weak_direction_min_component);
  v.Field("weak_direction_min_points", c.weak_direction_min_points);
  v.Field("min_residual_sigma_m", c.min_residual_sigma_m);
  v.Field("weight_by_range_noise", c.weight_by_range_noise);
}

template <class V>
void VisitFields(V& v, TagDetectorConfig& c) {
  v.Field("family", c.family);
  v.Field("decimate", c.decimate);
  v.Field("sigma_px", c.sigma_px);
  v.Field("refine_edges", c.refine_edges);
  v.Field("decode_sharpening", c.decode_sharpening);
  v.Field("min_white_black_diff", c.min_white_black_diff);
  v.Field("threads", c.threads);
  v.Field("max_hamming", c.max_hamming);
  v.Field("min_decision_margin", c.min_decision_margin);
  v.Field("amplitude_upsample", c.amplitude_upsample);
  v.Field("amplitude_low_percentile", c.amplitude_low_percentile);
  v.Field("amplitude_high_percentile", c.amplitude_high_percentile);
}

template <class V>
void VisitFields(V& v, TagCovarianceConfig& c) {
  v.Field("corner_sigma_px", c.corner_sigma_px);
  v.Field("tilt_factor", c.tilt_factor);
  v.Field("min_cos_view", c.min_cos_view);
}

template <class V>
void VisitFields(V& v, PlaneRansacConfig& c) {
  v.Field("iterations", c.iterations);
  v.Field("inlier_threshold_m", c.inlier_threshold_m);
  v.Field("min_inliers", c.min_inliers);
  v.Field("seed", c.seed);
}

template <class V>
void VisitFields(V& v, TagRefineConfig& c) {
  v.Section("ransac", c.ransac);
  v.Field("region_scale", c.region_scale);
  v.Field("min_points", c.min_points);
  v.Field("depth_sigma_m", c.depth_sigma_m);
  v.Field("offset_floor_m", c.offset_floor_m);
  v.Field("tilt_floor_rad", c.tilt_floor_rad);
  v.Field("max_normal_change_deg", c.max_normal_change_deg);
  v.Field("max_innovation_chi2", c.max_innovation_chi2);
}

template <class V>
void VisitFields(V& v, LandmarkObserverConfig& c) {
  v.Field("use_amplitude", c.use_amplitude);
  v.Field("use_rgb", c.use_rgb);
  v.Field("max_rgb_depth_dt_s", c.max_rgb_depth_dt_s);
  v.Field("min_side_rgb_px", c.min_side_rgb_px);
  v.Field("min_side_amplitude_px", c.min_side_amplitude_px);
  v.Field("border_margin_px", c.border_margin_px);
  v.Field("max_blur_sigma_px", c.max_blur_sigma_px);
  v.Field("max_object_space_error", c.max_object_space_error);
  v.Section("covariance", c.covariance);
  v.Section("refine", c.refine);
}

template <class V>
void VisitFields(V& v, OdometryConsistencyConfig& c) {
  v.Field("enabled", c.enabled);
  v.Field("min_information_ratio", c.min_information_ratio);
  v.Field("false_alarm_probability", c.false_alarm_probability);
  v.Field("inflation_factor", c.inflation_factor);
  v.Field("max_encoder_gap_s", c.max_encoder_gap_s);
  v.Field("max_guess_extrapolation_s", c.max_guess_extrapolation_s);
}

// Loop-closure search and verification (keys flat in the pipeline's `loop_closure:` section).
template <class V>
void VisitFields(V& v, LoopClosureConfig& c) {
  v.Field("enabled", c.enabled);
  v.Field("min_keyframe_separation", c.min_keyframe_separation);
  v.Field("min_travel_m", c.min_travel_m);
  v.Field("drift_floor_m", c.drift_floor_m);
  v.Field("drift_m_per_m", c.drift_m_per_m);
  v.Field("drift_floor_rad", c.drift_floor_rad);
  v.Field("drift_rad_per_m", c.drift_rad_per_m);
  v.Field("max_search_radius_m", c.max_search_radius_m);
  v.Field("min_search_overlap", c.min_search_overlap);
  v.Field("max_candidates", c.max_candidates);
  v.Field("sample_points", c.sample_points);
  v.Field("stage_max_correspondence_m", c.stage_max_correspondence_m);
  v.Field("stage_max_iterations", c.stage_max_iterations);
  v.Field("yaw_step_deg", c.yaw_step_deg);
  v.Field("yaw_steps", c.yaw_steps);
  v.Field("min_overlap", c.min_overlap);
  v.Field("overlap_tolerance_m", c.overlap_tolerance_m);
  v.Field("min_inlier_fraction", c.min_inlier_fraction);
  v.Field("max_rmse_m", c.max_rmse_m);
  v.Field("min_hessian_eigenvalue", c.min_hessian_eigenvalue);
  v.Field("min_constrained_directions", c.min_constrained_directions);
  v.Field("max_prediction_bounds", c.max_prediction_bounds);
}

template <class V>
void VisitFields(V& v, AppearanceConfig& c) {
  v.Field("enabled", c.enabled);
  v.Field("image_width_px", c.image_width_px);
  v.Field("index_spacing_m", c.index_spacing_m);
  v.Field("max_features", c.max_features);
  v.Field("fast_threshold", c.fast_threshold);
  v.Field("max_ratio", c.max_ratio);
  v.Field("lift_radius_px", c.lift_radius_px);
  v.Field("min_matches", c.min_matches);
  v.Field("min_pnp_inliers", c.min_pnp_inliers);
  v.Field("pnp_reprojection_px", c.pnp_reprojection_px);
  v.Field("max_candidates", c.max_candidates);
  v.Field("shortlist_size", c.shortlist_size);
  v.Field("shortlist_max_distance_bits", c.shortlist_max_distance_bits);
  v.Field("bound_m", c.bound_m);
  v.Field("bound_rad", c.bound_rad);
}

template <class V>
void VisitFields(V& v, TagSearchRegionConfig& c) {
  v.Field("enabled", c.enabled);
  v.Field("min_margin_px", c.min_margin_px);
  v.Field("size_margin", c.size_margin);
  v.Field("sigma_factor", c.sigma_factor);
  v.Field("max_area_fraction", c.max_area_fraction);
  v.Field("skip_colour_without_tags", c.skip_colour_without_tags);
}

// The frontend's keys sit at the top level of the pipeline config (--config FILE).
template <class V>
void VisitFields(V& v, KeyframeFrontendConfig& c) {
  v.Section("keyframes", c.keyframes);
  v.Field("use_odometry", c.use_odometry);
  v.Field("use_icp", c.use_icp);
  v.Field("use_landmarks", c.use_landmarks);
  v.Enum("odometry_source", c.odometry_source, kOdometrySourceNames);
  v.Section("wheel_odometry", c.wheel_odometry);
  v.Section("pose_odometry", c.pose_odometry);
  v.Section("odometry_consistency", c.odometry_consistency);
  v.Field("icp_max_width_px", c.icp_max_width_px);
  v.Field("icp_target_max_width_px", c.icp_target_max_width_px);
  v.Field("icp_refine_keyframes", c.icp_refine_keyframes);
  v.Field("icp_refine_max_deviation_m", c.icp_refine_max_deviation_m);
  v.Field("icp_refine_max_deviation_deg", c.icp_refine_max_deviation_deg);
  v.Section("icp_cloud", c.icp_cloud);
  v.Section("icp", c.icp);
  v.Field("icp_window_from_footprint", c.icp_window_from_footprint);
  v.Field("icp_min_inlier_fraction", c.icp_min_inlier_fraction);
  v.Field("icp_information_scale", c.icp_information_scale);
  v.Field("icp_min_sigma_m", c.icp_min_sigma_m);
  v.Field("icp_min_sigma_rad", c.icp_min_sigma_rad);
  v.Field("icp_max_deviation_m", c.icp_max_deviation_m);
  v.Field("icp_max_deviation_deg", c.icp_max_deviation_deg);
  v.Field("icp_guess_calibrated", c.icp_guess_calibrated);
  v.Section("tags", c.tags);
  v.Enum("tag_detection", c.tag_detection, kTagDetectionNames);
  v.Field("tag_blind_interval_s", c.tag_blind_interval_s);
  v.Field("tag_view_margin", c.tag_view_margin);
  v.Field("tag_max_range_m", c.tag_max_range_m);
  v.Section("tag_search", c.tag_search);
  v.Section("landmark_observer", c.landmark_observer);
  v.Field("landmark_extrinsic_sigma_rad", c.landmark_extrinsic_sigma_rad);
  v.Field("landmark_extrinsic_sigma_m", c.landmark_extrinsic_sigma_m);
  v.Field("colorize", c.colorize);
  v.Field("map_max_width_px", c.map_max_width_px);
}

}  // namespace tofslam::frontend
