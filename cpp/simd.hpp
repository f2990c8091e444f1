// Function multiversioning: on x86-64 with GCC a function marked QSSCONTROL_SIMD_CLONES is
// compiled for AVX2 and for the baseline, and the loader picks one by the CPU's features, so
// the same build runs everywhere and uses wide vectors where they exist. Code it calls must be
// inlined into it (QSSCONTROL_INLINE, or flatten) to be compiled for the wide target too.
//
// The clone is "avx2", a feature test, not "arch=haswell": GCC resolves an arch= clone with
// __builtin_cpu_is, which is false on every AMD processor (an EPYC with AVX2 ran the baseline
// copy). AVX2 without FMA also keeps both copies' rounding the same (no fused multiply-add to
// contract into), so a run gives the same numbers bit for bit on any x86-64.
#pragma once

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
#define QSSCONTROL_SIMD_CLONES __attribute__((target_clones("avx2", "default")))
#define QSSCONTROL_INLINE __attribute__((always_inline)) inline
#else
#define QSSCONTROL_SIMD_CLONES
#define QSSCONTROL_INLINE inline
#endif
