// TOFSLAM_VECTOR_CLONES before a hot loop's function: GCC compiles it twice, for AVX2 and for
// the baseline x86-64 (SSE2, what Debian's packages assume), and the loader picks the one this CPU
// runs (function multi-versioning, an ifunc). AVX2 without FMA: no contraction, so both clones
// give the same bits. Elsewhere (Clang, other CPUs) the function is compiled once, as before.
#pragma once

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
#define TOFSLAM_VECTOR_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define TOFSLAM_VECTOR_CLONES
#endif
