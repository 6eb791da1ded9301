// Loop closing's settings (apps/pipeline/loop_closing.h): the detector's, the global graph's and
// the benchmark's false-closure switch. Its own file so config readers need no Ceres.
#pragma once

#include <string>

#include "backend/global_graph_config.h"
#include "frontend/appearance_index.h"
#include "frontend/loop_closure_detector.h"

namespace tofslam::pipeline {

struct LoopClosingConfig {
  frontend::LoopClosureConfig
      detector;  // detector.enabled switches loop closing (window mode only)
  backend::GlobalGraphConfig graph;
  // The appearance fallback: while the geometric search cannot reach the older keyframes (after
  // a break in the relative measurements), ORB features of the colour images propose them.
  frontend::AppearanceConfig appearance;
  // Benchmark switch: at this keyframe index (>= 0) a wrong closure is added on purpose, claiming
  // the keyframe sits where the keyframe inject_false_loop_gap keyframes earlier was (identity
  // relative pose, with a confident information of 1 cm / 0.5 deg); -1: off.
  int inject_false_loop_at_keyframe = -1;
  int inject_false_loop_gap = 60;
  // The global graph solved on a thread of its own (slam_live's default): the keyframes, faults and
  // closures that arrive meanwhile wait for it, and the window takes the correction at the first
  // keyframe after the solve (so results depend on timing). Offline: solved in line.
  bool solve_in_background = false;
  // Closures accepted within this many keyframes of the last solve wait for the next one (a
  // revisit gives a closure at nearly every keyframe; each solve is the whole graph). 1: every
  // keyframe with a closure solves.
  int min_keyframes_between_solves = 10;
  // After a keyframe with an accepted closure the geometric search waits this many keyframes. A
  // revisit would give a closure at nearly every keyframe, and those are not independent: the
  // same walls from nearly the same poses, ICP holding its weak directions at the same
  // prediction. Counted as independent, their information adds up and holds the graph (the wheel
  // scale on a revisited corridor: docs/experiments.md, "One closure per 10 keyframes"). The
  // appearance search after a break is not held back. 1: every keyframe.
  int min_keyframes_between_closures = 10;
  std::string Validate() const;  // "" when valid, else "field: problem"
};

}  // namespace tofslam::pipeline
