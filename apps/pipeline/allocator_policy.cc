// mallopt on glibc; nothing elsewhere.
#include "apps/pipeline/allocator_policy.h"

#include <cstdlib>  // defines __GLIBC__ on glibc

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace tofslam::pipeline {

void KeepFreedMemoryForReuse() {
#if defined(__GLIBC__)
  (void)mallopt(M_MMAP_THRESHOLD, 32 << 20);
  (void)mallopt(M_TRIM_THRESHOLD, 64 << 20);
#endif
}

}  // namespace tofslam::pipeline
