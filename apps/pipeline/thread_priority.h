// The pipeline's helper threads (prefetch workers, keyframe completion, the keyframe thread) get
// a name (top -H, perf) and a lower priority: with more threads than cores the frontend's thread
// is the critical path, and the helpers should take the cores it leaves idle instead of time
// slices from it.
#pragma once

#include <string>

namespace tofslam::pipeline {

// The helpers' nice increment (its figures: docs/experiments.md, "The main job on two threads").
constexpr int kHelperNice = 10;

// Names the calling thread (at most 15 characters are kept) and raises its nice value by
// kHelperNice (Linux: nice is per thread). Best effort: a failure leaves the thread as it was.
void ConfigureHelperThread(const std::string& name);

}  // namespace tofslam::pipeline
