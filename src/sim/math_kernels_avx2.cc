// AVX2 + SLEEF versions of the batched kernels (3.5-ulp functions where SLEEF has them, 1-ulp exp). Vehicles whose
// result is trivially exact (on the lane centre, heading 0) skip the transcendental calls; the rest are packed 4 at
// a time.
#include <immintrin.h>
#include <sleef.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "sratrl/sim/controller.h"
#include "sratrl/sim/math_kernels.h"
#include "sratrl/sim/math_kernels_isa.h"
#include "sratrl/sim/numeric.h"
#include "sratrl/sim/params.h"

namespace sratrl::sim::avx2 {
namespace {

inline __m256d Clip4(__m256d v, __m256d lo, __m256d hi) { return _mm256_min_pd(_mm256_max_pd(v, lo), hi); }

inline __m256d Abs4(__m256d v) { return _mm256_andnot_pd(_mm256_set1_pd(-0.0), v); }

// utils.not_zero with eps = 0.01.
inline __m256d NotZero4(__m256d v) {
  const __m256d eps = _mm256_set1_pd(1e-2);
  const __m256d big = _mm256_cmp_pd(Abs4(v), eps, _CMP_GT_OQ);
  const __m256d nonneg = _mm256_cmp_pd(v, _mm256_setzero_pd(), _CMP_GE_OQ);
  const __m256d small = _mm256_blendv_pd(_mm256_set1_pd(-1e-2), eps, nonneg);
  return _mm256_blendv_pd(small, v, big);
}

// wrap_to_pi for arguments whose x + pi lies in [0, 2pi) (fmod is then the identity); others go scalar.
inline __m256d WrapToPi4(__m256d x) {
  const __m256d pi = _mm256_set1_pd(std::numbers::pi);
  const __m256d t = _mm256_add_pd(x, pi);
  const __m256d in_range = _mm256_and_pd(_mm256_cmp_pd(t, _mm256_setzero_pd(), _CMP_GE_OQ),
                                         _mm256_cmp_pd(t, _mm256_set1_pd(2 * std::numbers::pi), _CMP_LT_OQ));
  if (_mm256_movemask_pd(in_range) == 0xF) return _mm256_sub_pd(t, pi);
  alignas(32) double v[4];
  _mm256_store_pd(v, x);
  for (double& e : v) e = WrapToPi(e);
  return _mm256_load_pd(v);
}

// base[idx[k]] for k < 4 (the masked form: GCC 12 warns about the unmasked one's internal source operand).
inline __m256d Gather4(const double* base, __m128i idx) {
  const __m256d all = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
  return _mm256_mask_i32gather_pd(_mm256_setzero_pd(), base, idx, all, 8);
}

// Scratch for packing the non-trivial vehicles into whole vectors of 4 (fixed capacity, no allocation per call).
struct Pack {
  std::vector<int> idx;
  std::vector<double> a, b, c, o1, o2, o3;
  int n = 0;
  void Reset(int capacity) {
    const auto m = static_cast<std::size_t>(capacity) + 4;
    if (idx.size() < m) {
      idx.resize(m);
      for (auto* v : {&a, &b, &c, &o1, &o2, &o3}) v->resize(m);
    }
    n = 0;
  }
  void Add(int i, double x, double y = 1.0, double z = 1.0) {
    idx[n] = i;
    a[n] = x;
    b[n] = y;
    c[n] = z;
    ++n;
  }
  // Pads to a multiple of 4 with harmless inputs; returns the padded count.
  int Padded() {
    const int m = (n + 3) / 4 * 4;
    for (int k = n; k < m; ++k) a[k] = b[k] = c[k] = 1.0;
    return m;
  }
};

Pack& Scratch(int capacity) {
  thread_local Pack pack;
  pack.Reset(capacity);
  return pack;
}

}  // namespace

void Steering(const ControllerParams& c, double half_length, int n, const double* r, const double* heading,
              const double* speed, double* out, double* half_tan) {
  Pack& p = Scratch(n);
  for (int i = 0; i < n; ++i) {
    if (!SmallAngleSteering(c, half_length, r[i], heading[i], speed[i], &out[i], &half_tan[i])) {
      p.Add(i, r[i], heading[i], speed[i]);
    }
  }
  if (p.n == 0) return;
  const int padded = p.Padded();
  const __m256d one = _mm256_set1_pd(1.0), minus_one = _mm256_set1_pd(-1.0);
  const __m256d quarter_pi = _mm256_set1_pd(std::numbers::pi / 4);
  const __m256d minus_quarter_pi = _mm256_set1_pd(-std::numbers::pi / 4);
  const __m256d kp_lat = _mm256_set1_pd(-(1 / c.tau_lateral)), kp_head = _mm256_set1_pd(1 / c.tau_heading);
  const __m256d half_len = _mm256_set1_pd(half_length), two = _mm256_set1_pd(2.0);
  const __m256d max_st = _mm256_set1_pd(c.max_steering), min_st = _mm256_set1_pd(-c.max_steering);
  static const double kClippedTan = 0.5 * std::tan(ControllerParams{}.max_steering);
  const __m256d clipped_tan =
      _mm256_set1_pd(c.max_steering == ControllerParams{}.max_steering ? kClippedTan : 0.5 * std::tan(c.max_steering));
  const __m256d sign_mask = _mm256_set1_pd(-0.0);
  for (int k = 0; k < padded; k += 4) {
    const __m256d rv = _mm256_loadu_pd(&p.a[k]), hv = _mm256_loadu_pd(&p.b[k]), vv = _mm256_loadu_pd(&p.c[k]);
    const __m256d nz = NotZero4(vv);
    const __m256d lat_cmd = _mm256_mul_pd(kp_lat, rv);
    const __m256d head_cmd = Sleef_asind4_u35(Clip4(_mm256_div_pd(lat_cmd, nz), minus_one, one));
    const __m256d head_ref = _mm256_add_pd(_mm256_setzero_pd(), Clip4(head_cmd, minus_quarter_pi, quarter_pi));
    const __m256d rate = _mm256_mul_pd(kp_head, WrapToPi4(_mm256_sub_pd(head_ref, hv)));
    // slip = asin(z) is only needed through tan(slip) = z / sqrt(1 - z^2).
    const __m256d z = Clip4(_mm256_mul_pd(_mm256_div_pd(half_len, nz), rate), minus_one, one);
    const __m256d tan_slip = _mm256_div_pd(z, _mm256_sqrt_pd(_mm256_sub_pd(one, _mm256_mul_pd(z, z))));
    const __m256d raw = Sleef_atand4_u35(_mm256_mul_pd(two, tan_slip));
    const __m256d steer = Clip4(raw, min_st, max_st);
    // tan(steering) / 2 is tan(slip) unless the steering was clipped.
    const __m256d was_clipped = _mm256_cmp_pd(steer, raw, _CMP_NEQ_UQ);
    const __m256d clip_tan = _mm256_or_pd(clipped_tan, _mm256_and_pd(sign_mask, steer));
    _mm256_storeu_pd(&p.o1[k], steer);
    _mm256_storeu_pd(&p.o2[k], _mm256_blendv_pd(tan_slip, clip_tan, was_clipped));
  }
  for (int j = 0; j < p.n; ++j) {
    out[p.idx[j]] = p.o1[j];
    half_tan[p.idx[j]] = p.o2[j];
  }
}

void BicycleRates(double half_length, int n, const BicycleInputs& in, double* __restrict vx, double* __restrict vy,
                  double* __restrict w) {
  // Plain arithmetic: the compiler vectorises this loop (AVX2 for this file).
  const double* __restrict ht = in.half_tan;
  const double* __restrict ch = in.cos_h;
  const double* __restrict sh = in.sin_h;
  const double* __restrict v = in.speed;
  for (int i = 0; i < n; ++i) {
    const double t = ht[i];
    const double cb = 1.0 / std::sqrt(1.0 + t * t);
    const double sb = t * cb;
    vx[i] = v[i] * (ch[i] * cb - sh[i] * sb);
    vy[i] = v[i] * (sh[i] * cb + ch[i] * sb);
    w[i] = v[i] * sb / half_length;
  }
}

void SinCos(int n, const int* idx, const double* heading, double* c, double* s) {
  Pack& p = Scratch(n);
  for (int k = 0; k < n; ++k) {
    const int i = idx[k];
    if (std::abs(heading[i]) < kSmallAngle) {  // sin h = h and cos h = 1 in double precision
      c[i] = 1.0;
      s[i] = heading[i];
    } else {
      p.Add(i, heading[i]);
    }
  }
  if (p.n == 0) return;
  const int padded = p.Padded();
  for (int k = 0; k < padded; k += 4) {
    const Sleef___m256d_2 cs = Sleef_sincosd4_u35(_mm256_loadu_pd(&p.a[k]));
    _mm256_storeu_pd(&p.o1[k], cs.y);
    _mm256_storeu_pd(&p.o2[k], cs.x);
  }
  for (int j = 0; j < p.n; ++j) {
    c[p.idx[j]] = p.o1[j];
    s[p.idx[j]] = p.o2[j];
  }
}

void FreeRoad(double comfort_acc, int n, const double* speed, const double* v0, const double* delta, double* out,
              double* log_ratio) {
  // x^delta = exp(delta log x): several times cheaper than SLEEF's pow, a few ulp from glibc's.
  const __m256d a = _mm256_set1_pd(comfort_acc), one = _mm256_set1_pd(1.0), zero = _mm256_setzero_pd();
  int i = 0;
  for (; i + 4 <= n; i += 4) {
    const __m256d ratio =
        _mm256_div_pd(_mm256_max_pd(_mm256_loadu_pd(speed + i), zero), Abs4(NotZero4(_mm256_loadu_pd(v0 + i))));
    const __m256d lr = Sleef_logd4_u35(ratio);
    _mm256_storeu_pd(log_ratio + i, lr);
    const __m256d pw = Sleef_expd4_u10(_mm256_mul_pd(_mm256_loadu_pd(delta + i), lr));
    // log(0) = -inf gives exp(-inf) = 0, as pow(0, delta) for delta > 0.
    _mm256_storeu_pd(out + i, _mm256_mul_pd(a, _mm256_sub_pd(one, pw)));
  }
  if (i < n) {  // the last 1-3 cars through one padded vector, not scalar libm calls
    alignas(32) double sp[4] = {1, 1, 1, 1}, tv[4] = {1, 1, 1, 1}, dl[4] = {1, 1, 1, 1}, o[4], lr[4];
    for (int k = 0; i + k < n; ++k) {
      sp[k] = speed[i + k];
      tv[k] = v0[i + k];
      dl[k] = delta[i + k];
    }
    const __m256d ratio = _mm256_div_pd(_mm256_max_pd(_mm256_load_pd(sp), zero), Abs4(NotZero4(_mm256_load_pd(tv))));
    const __m256d l = Sleef_logd4_u35(ratio);
    _mm256_store_pd(lr, l);
    _mm256_store_pd(o, _mm256_mul_pd(a, _mm256_sub_pd(one, Sleef_expd4_u10(_mm256_mul_pd(_mm256_load_pd(dl), l)))));
    for (int k = 0; i + k < n; ++k) {
      out[i + k] = o[k];
      log_ratio[i + k] = lr[k];
    }
  }
}

bool OwnLaneIdm(const IdmParams& p, double two_sqrt_ab, int n, const OwnLaneInputs& in, double* out) {
  // 4 cars at a time, their leaders' state gathered; a car without a leader gathers its own (a harmless dummy term
  // that the blend discards).
  const __m256d d0 = _mm256_set1_pd(p.distance_wanted), time_wanted = _mm256_set1_pd(p.time_wanted);
  const __m256d a = _mm256_set1_pd(p.comfort_acc_max), denom = _mm256_set1_pd(two_sqrt_ab);
  const __m128i minus_one = _mm_set1_epi32(-1), minus_two = _mm_set1_epi32(-2);
  __m128i unknown = _mm_setzero_si128();
  int i = 0;
  for (; i + 4 <= n; i += 4) {
    const __m128i f = _mm_loadu_si128(reinterpret_cast<const __m128i*>(in.front + i));
    const __m128i has = _mm_cmpgt_epi32(f, minus_one);
    unknown = _mm_or_si128(unknown, _mm_cmpeq_epi32(f, minus_two));
    const __m128i j = _mm_blendv_epi8(_mm_setr_epi32(i, i + 1, i + 2, i + 3), f, has);
    const __m256d vj = Gather4(in.speed, j), cj = Gather4(in.cos_h, j);
    const __m256d sj = Gather4(in.sin_h, j), xj = Gather4(in.x, j);
    const __m256d c = _mm256_loadu_pd(in.cos_h + i), s = _mm256_loadu_pd(in.sin_h + i);
    const __m256d v = _mm256_loadu_pd(in.speed + i), x = _mm256_loadu_pd(in.x + i);
    const __m256d dvx = _mm256_sub_pd(_mm256_mul_pd(v, c), _mm256_mul_pd(vj, cj));
    const __m256d dvy = _mm256_sub_pd(_mm256_mul_pd(v, s), _mm256_mul_pd(vj, sj));
    const __m256d closing = _mm256_add_pd(_mm256_mul_pd(dvx, c), _mm256_mul_pd(dvy, s));
    const __m256d desired = _mm256_add_pd(_mm256_add_pd(d0, _mm256_mul_pd(v, time_wanted)),
                                          _mm256_div_pd(_mm256_mul_pd(v, closing), denom));
    const __m256d q = _mm256_div_pd(desired, NotZero4(_mm256_sub_pd(xj, x)));
    const __m256d free_road = _mm256_loadu_pd(in.free_road + i);
    const __m256d with_leader = _mm256_sub_pd(free_road, _mm256_mul_pd(a, _mm256_mul_pd(q, q)));
    const __m256d has_pd = _mm256_castsi256_pd(_mm256_cvtepi32_epi64(has));
    _mm256_storeu_pd(out + i, _mm256_blendv_pd(free_road, with_leader, has_pd));
  }
  bool any_unknown = _mm_movemask_epi8(unknown) != 0;
  for (; i < n; ++i) {  // the last 1-3 cars: the same operations, one at a time
    any_unknown |= in.front[i] == -2;
    out[i] = OwnLaneIdmOne(p, two_sqrt_ab, in, i, false);
  }
  return any_unknown;
}

}  // namespace sratrl::sim::avx2
