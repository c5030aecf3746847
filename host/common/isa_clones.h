// TPDE_AVX2_CLONES: a hot host function compiled twice, for the baseline x86-64 and for AVX2, the
// loader picking one by the CPU (target_clones: an ifunc, so glibc on x86-64 only; elsewhere the
// macro is empty). Either clone does the same float operations in the same order: the build
// contracts none (-ffp-contract=off) and the AVX2 target adds no FMA, so the results are the same
// bytes; AVX2's gain is its rounding instructions (floor), three-operand forms and wider registers.
// Only what is inlined into the function is compiled twice. Cautions: give each cloned function a
// name unique in the project, anonymous namespace or not (clang 14 makes the resolver of an
// internal function a global symbol, so two same-named ones collide at link time), and a
// ThreadSanitizer build would need the macro empty (its entry hook would run in the resolver,
// before the sanitizer starts).
#pragma once
#include <cstddef>  // defines __GLIBC__ where glibc is the C library

#if defined(__x86_64__) && defined(__GNUC__) && defined(__GLIBC__) && !defined(__SANITIZE_THREAD__)
#define TPDE_AVX2_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define TPDE_AVX2_CLONES
#endif
