#include "apps/pipeline/loop_closing_config.h"

namespace tofslam::pipeline {

std::string LoopClosingConfig::Validate() const {
  if (auto e = detector.Validate(); !e.empty()) return e;
  if (auto e = graph.Validate(); !e.empty()) return "graph." + e;
  if (auto e = appearance.Validate(); !e.empty()) return "appearance." + e;
  if (inject_false_loop_at_keyframe < -1) return "inject_false_loop_at_keyframe: must be >= -1";
  if (inject_false_loop_gap < 1) return "inject_false_loop_gap: must be >= 1";
  if (min_keyframes_between_solves < 1 || min_keyframes_between_solves > 100000)
    return "min_keyframes_between_solves: must be in [1, 100000]";
  if (min_keyframes_between_closures < 1 || min_keyframes_between_closures > 100000)
    return "min_keyframes_between_closures: must be in [1, 100000]";
  return "";
}

}  // namespace tofslam::pipeline
