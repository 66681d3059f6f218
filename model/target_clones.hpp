// GYROGATE_TARGET_CLONES: compile a hot numeric kernel for AVX-512, AVX2 and the baseline, the
// loader picking one per machine (GCC/clang function multiversioning through an ifunc resolver).
//
// Not under ThreadSanitizer: the resolver is instrumented like any function and runs while the
// dynamic loader relocates the program, before the TSan runtime exists, so the program crashes
// at start. There the kernels are compiled once, for the baseline.
#pragma once

#if defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define GYROGATE_NO_TARGET_CLONES 1
#endif
#endif
#if defined(__SANITIZE_THREAD__)
#define GYROGATE_NO_TARGET_CLONES 1
#endif

#if defined(GYROGATE_NO_TARGET_CLONES)
#define GYROGATE_TARGET_CLONES
#else
#define GYROGATE_TARGET_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#endif
