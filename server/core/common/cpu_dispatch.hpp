#pragma once
// KINEDYN_AVX_CLONES in front of a hot function's definition compiles it twice, for baseline
// x86-64 (SSE2) and for AVX, and picks one when the program loads (function
// multi-versioning: an ifunc resolved by CPUID), so the build stays portable.  AVX's VEX
// encodings are three-operand: the register copies SSE2's two-operand arithmetic needs
// around every reused value go away (the skirt frame, tools/cloth_callgrind.sh: 16 % fewer
// instructions).  Not FMA or AVX2: a fused a * b + c rounds once, which would change
// results; AVX alone gives the same values, bit for bit.  Flattened: everything the function
// calls is inlined into it (a helper left out of line would run its baseline code).  Off in
// sanitizer builds, which check the source's logic the same on either path, and where the
// compiler lacks the attribute.
#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(undefined_behavior_sanitizer)
#define KINEDYN_SANITIZED 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define KINEDYN_SANITIZED 1
#endif

#if defined(__x86_64__) && defined(__has_attribute) && !defined(KINEDYN_SANITIZED)
#if __has_attribute(target_clones)
#define KINEDYN_AVX_CLONES [[gnu::target_clones("avx", "default"), gnu::flatten]]
// With FMA (and the AVX it implies) too, for the cloth frame, whose results may change at
// rounding level: the build's -std=gnu++20 lets the compiler contract a * b + c into one
// fused instruction that rounds once (fewer instructions, a shorter dependency chain), so
// a machine with FMA and one without differ in the last bits.
#define KINEDYN_FMA_CLONES [[gnu::target_clones("fma", "avx", "default"), gnu::flatten]]
// With AVX2 too, for loops whose vectorisation needs 256-bit integer operations (bit masks).
#define KINEDYN_AVX2_CLONES [[gnu::target_clones("avx2", "avx", "default"), gnu::flatten]]
#endif
#endif
#ifndef KINEDYN_AVX_CLONES
#define KINEDYN_AVX_CLONES
#endif
#ifndef KINEDYN_FMA_CLONES
#define KINEDYN_FMA_CLONES
#endif
#ifndef KINEDYN_AVX2_CLONES
#define KINEDYN_AVX2_CLONES
#endif
