// The field list of the whole pipeline config (sensors/config_fields.h): the frontend's keys at
// the top level, then the estimator's and the map's sections. The strict loader, report.json's
// "config" and `--set` all go through it.
#pragma once

#include "apps/pipeline/pipeline_config.h"
#include "backend/estimator_config_fields.h"
#include "frontend/frontend_config_fields.h"
#include "map/voxel_map_config_fields.h"

namespace tofslam::pipeline {

// `loop_closure:` the detector's keys, the benchmark's false-loop switch and the `graph:` section.
template <class V>
void VisitFields(V& v, LoopClosingConfig& c) {
  frontend::VisitFields(v, c.detector);
  v.Field("inject_false_loop_at_keyframe", c.inject_false_loop_at_keyframe);
  v.Field("inject_false_loop_gap", c.inject_false_loop_gap);
  v.Field("solve_in_background", c.solve_in_background);
  v.Field("min_keyframes_between_solves", c.min_keyframes_between_solves);
  v.Field("min_keyframes_between_closures", c.min_keyframes_between_closures);
  v.Section("graph", c.graph);
  v.Section("appearance", c.appearance);
}

template <class V>
void VisitFields(V& v, PipelineConfig& c) {
  v.Enum("mode", c.mode, backend::kEstimatorModeNames);
  frontend::VisitFields(v, static_cast<frontend::KeyframeFrontendConfig&>(c));
  v.Field("build_map", c.build_map);
  v.Section("map", c.map);
  v.Section("grid", c.grid);
  backend::VisitEstimatorSections(v, c.estimator);
  v.Field("initial_pose_from_groundtruth", c.initial_pose_from_groundtruth);
  v.Field("final_batch", c.final_batch);
  v.Section("loop_closure", c.loop_closure);
}

}  // namespace tofslam::pipeline
