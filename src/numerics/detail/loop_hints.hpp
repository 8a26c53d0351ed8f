#pragma once
// Compiler hints for the element-wise vector kernels of the CVODE adapters (1D serial N_Vector
// ops, 2D PETSc ops), defined once for both.
//
// SEGMIX_IVDEP, before a loop: the loop is element-wise (z_i depends only on x_i, y_i), so an
// in-place call (z == x or z == y) is safe to vectorise; partial overlaps never occur between
// N_Vectors. GCC needs the promise (without it the possible aliasing keeps the loops scalar).
// clang does not know GCC's pragma (-Wunknown-pragmas, once per loop); its own loop vectoriser
// versions such a loop with a runtime overlap check, so nothing is needed there (its
// vectorize(assume_safety) would warn, -Wpass-failed, wherever the sanitizer instrumentation
// keeps a loop scalar).
//
// SEGMIX_MULTIVERSION, before a function: compiled twice, for AVX2 and for baseline x86-64, and
// the loader picks the one the processor supports (GCC function multi-versioning): no -march
// flag is needed.

#if defined(__clang__)
#define SEGMIX_IVDEP
#else
#define SEGMIX_IVDEP _Pragma("GCC ivdep")
#endif

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define SEGMIX_MULTIVERSION __attribute__((target_clones("avx2", "default")))
#else
#define SEGMIX_MULTIVERSION
#endif
