// AVX-512 form of the free-road kernel: 8 cars per exp. SLEEF's 8-wide exp is the 4-wide one's algorithm lane for
// lane (checked bit for bit over 1.6e7 arguments), the log stays 4-wide (SLEEF 3.5's 8-wide log measured several
// times slower here), so the results are identical to the AVX2 kernel's, only faster.
// GCC 12's AVX-512 intrinsics pass _mm512_undefined_pd() as the unused merge source, which -Wmaybe-uninitialized
// flags inside the header (GCC bug 105593).
#if !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <immintrin.h>
#include <sleef.h>

#include "sratrl/sim/math_kernels_isa.h"

namespace sratrl::sim::avx512 {

void FreeRoad(double comfort_acc, int n, const double* speed, const double* v0, const double* delta, double* out,
              double* log_ratio) {
  const __m512d a = _mm512_set1_pd(comfort_acc), one = _mm512_set1_pd(1.0), zero = _mm512_setzero_pd();
  const __m512d eps = _mm512_set1_pd(1e-2), minus_eps = _mm512_set1_pd(-1e-2);
  int i = 0;
  for (; i + 8 <= n; i += 8) {
    // utils.not_zero(v0) then its absolute value: |v0| > eps ? |v0| : eps (both signs of the eps give eps).
    const __m512d t = _mm512_loadu_pd(v0 + i);
    const __m512d abs_t = _mm512_abs_pd(t);
    const __mmask8 big = _mm512_cmp_pd_mask(abs_t, eps, _CMP_GT_OQ);
    const __mmask8 nonneg = _mm512_cmp_pd_mask(t, zero, _CMP_GE_OQ);
    const __m512d small = _mm512_abs_pd(_mm512_mask_blend_pd(nonneg, minus_eps, eps));
    const __m512d denom = _mm512_mask_blend_pd(big, small, abs_t);
    const __m512d ratio = _mm512_div_pd(_mm512_max_pd(_mm512_loadu_pd(speed + i), zero), denom);
    const __m256d lo = Sleef_logd4_u35avx2(_mm512_extractf64x4_pd(ratio, 0));
    const __m256d hi = Sleef_logd4_u35avx2(_mm512_extractf64x4_pd(ratio, 1));
    const __m512d lr = _mm512_insertf64x4(_mm512_insertf64x4(_mm512_setzero_pd(), lo, 0), hi, 1);
    _mm512_storeu_pd(log_ratio + i, lr);
    const __m512d pw = Sleef_expd8_u10avx512f(_mm512_mul_pd(_mm512_loadu_pd(delta + i), lr));
    _mm512_storeu_pd(out + i, _mm512_mul_pd(a, _mm512_sub_pd(one, pw)));
  }
  if (i < n) avx2::FreeRoad(comfort_acc, n - i, speed + i, v0 + i, delta + i, out + i, log_ratio + i);
}

}  // namespace sratrl::sim::avx512
