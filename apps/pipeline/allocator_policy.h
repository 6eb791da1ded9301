// How the process's allocator hands memory back to the kernel. glibc's defaults map every block
// above ~128 KB (a colour image, a keyframe's cloud) afresh and trim the heap eagerly, so each
// frame pays page faults for memory it freed a moment ago; the pipeline's apps keep such memory
// for reuse instead (figures: docs/experiments.md, "The main job on two threads").
#pragma once

namespace tofslam::pipeline {

// Call once at the start of main(): blocks below 32 MiB come from the heap, and up to 64 MiB of
// free heap stays mapped.
void KeepFreedMemoryForReuse();

}  // namespace tofslam::pipeline
