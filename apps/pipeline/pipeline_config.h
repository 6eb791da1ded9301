// Configuration of the whole pipeline: plain structs with defaults in code; `--config FILE`
// (YAML) overrides any of them, and an unknown key is an error naming file and line. The
// defaults are what every app uses; report.json prints the configuration a run used.
#pragma once

#include <string>

#include "apps/pipeline/loop_closing_config.h"
#include "backend/estimator.h"
#include "frontend/keyframe_frontend.h"
#include "map/color_voxel_map.h"
#include "map/occupancy_grid.h"

namespace tofslam::pipeline {

// The pipeline's settings: the frontend's (frontend/keyframe_frontend.h) and, here, the
// estimator's and the map's.
struct PipelineConfig : frontend::KeyframeFrontendConfig {
  backend::EstimatorMode mode = backend::EstimatorMode::kWindow;
  bool build_map = true;
  map::VoxelMapConfig map;
  map::OccupancyGridConfig grid;  // the 2D grid for navigation (map_grid.pgm/.yaml), from `map`
  backend::EstimatorOptions estimator;  // T_base_cam and landmarks come from the run
  // Use the run's first ground-truth pose as the start pose (the paper's robot starts at a
  // known position; the world frame is that of landmarks.yaml). Off: identity / first tag fix.
  bool initial_pose_from_groundtruth = true;
  // Re-optimize every keyframe in one batch at the end and build the map from those poses.
  bool final_batch = false;
  // Geometric loop closures and the global keyframe graph (window mode only; YAML section
  // `loop_closure`, `enabled: false` for ablations).
  LoopClosingConfig loop_closure;

  std::string Validate() const;
};

// Reads a YAML file onto `config` (the keys of apps/pipeline/pipeline_config_fields.h: mode,
// keyframes, use_*, icp_*, icp, icp_cloud, tags, landmark_observer, map, window, kf, ...).
// Throws InputError naming the file, the line and the key.
void LoadPipelineConfig(const std::string& path, PipelineConfig* config);
// `--set key.path=value` (e.g. icp.max_iterations=20, window.window_size=15) through the same
// reader; throws InputError naming the override.
void ApplyPipelineOverride(const std::string& key_value, PipelineConfig* config);

}  // namespace tofslam::pipeline
