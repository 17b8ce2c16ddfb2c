// Hot element-wise loops compiled for AVX-512, AVX2 and the baseline, the CPU's best picked at load time (the build
// itself targets the baseline x86-64; GCC's target_clones, elsewhere the baseline only).
#pragma once

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define SRATRL_VECTOR_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define SRATRL_VECTOR_CLONES
#endif
