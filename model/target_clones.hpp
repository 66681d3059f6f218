// GYROGATE_TARGET_CLONES: compile a hot numeric kernel for AVX-512, AVX2 and the baseline, the
// loader picking one per machine (GCC/clang function multiversioning through an ifunc resolver).
//
// Only on x86-64, and only with a compiler that has the attribute (GCC 6+, clang 14+): on any
// other architecture (aarch64: the Raspberry Pi CM4 and the arm64 modules the gateway runs on)
// the kernels are compiled once, for the target's baseline, where GCC vectorises their loops
// with the target's own vector unit (NEON/ASIMD on aarch64, part of the armv8-a baseline).
// Every clone and every architecture computes the same bits: the project compiles with
// -ffp-contract=off (CMakeLists.txt), so no clone fuses a multiply and an add that another
// does not, and the kernels do their IEEE operations in the order the source gives.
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
#if !defined(__x86_64__)
#define GYROGATE_NO_TARGET_CLONES 1
#endif
#if defined(__has_attribute)
#if !__has_attribute(target_clones)
#define GYROGATE_NO_TARGET_CLONES 1
#endif
#else
#define GYROGATE_NO_TARGET_CLONES 1
#endif

#if defined(GYROGATE_NO_TARGET_CLONES)
#define GYROGATE_TARGET_CLONES
#else
#define GYROGATE_TARGET_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#endif
