// Function multiversioning: on x86-64 with GCC a function marked QSSCONTROL_SIMD_CLONES is
// compiled for Haswell (AVX2, FMA) and for the baseline, and the loader picks one, so the same
// build runs everywhere and uses wide vectors where they exist. Code it calls must be inlined
// into it (QSSCONTROL_INLINE) to be compiled for the wide target too.
#pragma once

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
#define QSSCONTROL_SIMD_CLONES __attribute__((target_clones("arch=haswell", "default")))
#define QSSCONTROL_INLINE __attribute__((always_inline)) inline
#else
#define QSSCONTROL_SIMD_CLONES
#define QSSCONTROL_INLINE inline
#endif
