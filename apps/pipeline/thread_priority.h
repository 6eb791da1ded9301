// Lower scheduling priority for the pipeline's helper threads (prefetch workers, the keyframe
// thread): with more threads than cores, the frontend's thread is the critical path, and the
// helpers should take the cores it leaves idle instead of time slices from it.
#pragma once

namespace tofslam::pipeline {

// The helpers' nice increment: main job --threads 2 48 -> 55x real time, 7-Scenes 6.3 -> 6.8x
// against none (docs/experiments.md).
constexpr int kHelperNice = 10;

// Raises the calling thread's nice value by `increment` (Linux: nice is per thread). Best effort:
// a failure leaves the priority as it was.
void LowerCurrentThreadPriority(int increment);

}  // namespace tofslam::pipeline
