// AVX2 + SLEEF (1-ulp) versions of the batched kernels. Vehicles whose result is trivially exact (on the lane
// centre, heading 0) skip the transcendental calls; the rest are packed 4 at a time.
#include <immintrin.h>
#include <sleef.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "sratrl/sim/controller.h"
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

// Scratch for packing the non-trivial vehicles; sized to a multiple of 4.
struct Pack {
  std::vector<int> idx;
  std::vector<double> a, b, c, o1, o2, o3;
  int Size4() const { return static_cast<int>((idx.size() + 3) / 4 * 4); }
  void Pad() {
    const auto m = static_cast<std::size_t>(Size4());
    for (auto* v : {&a, &b, &c}) v->resize(m, 1.0);
    for (auto* v : {&o1, &o2, &o3}) v->resize(m);
  }
  void Clear() {
    idx.clear();
    for (auto* v : {&a, &b, &c, &o1, &o2, &o3}) v->clear();
  }
};

Pack& Scratch() {
  thread_local Pack pack;
  pack.Clear();
  return pack;
}

}  // namespace

void Steering(const ControllerParams& c, double half_length, int n, const double* r, const double* heading,
              const double* speed, double* out) {
  Pack& p = Scratch();
  for (int i = 0; i < n; ++i) {
    if (r[i] == 0 && heading[i] == 0) {
      out[i] = 0.0;
    } else {
      p.idx.push_back(i);
      p.a.push_back(r[i]);
      p.b.push_back(heading[i]);
      p.c.push_back(speed[i]);
    }
  }
  if (p.idx.empty()) return;
  p.Pad();
  const __m256d one = _mm256_set1_pd(1.0), minus_one = _mm256_set1_pd(-1.0);
  const __m256d quarter_pi = _mm256_set1_pd(std::numbers::pi / 4), minus_quarter_pi = _mm256_set1_pd(-std::numbers::pi / 4);
  const __m256d kp_lat = _mm256_set1_pd(-(1 / c.tau_lateral)), kp_head = _mm256_set1_pd(1 / c.tau_heading);
  const __m256d half_len = _mm256_set1_pd(half_length), two = _mm256_set1_pd(2.0);
  const __m256d max_st = _mm256_set1_pd(c.max_steering), min_st = _mm256_set1_pd(-c.max_steering);
  for (int k = 0; k < p.Size4(); k += 4) {
    const __m256d rv = _mm256_loadu_pd(&p.a[k]), hv = _mm256_loadu_pd(&p.b[k]), vv = _mm256_loadu_pd(&p.c[k]);
    const __m256d nz = NotZero4(vv);
    const __m256d lat_cmd = _mm256_mul_pd(kp_lat, rv);
    const __m256d head_cmd = Sleef_asind4_u10(Clip4(_mm256_div_pd(lat_cmd, nz), minus_one, one));
    const __m256d head_ref = _mm256_add_pd(_mm256_setzero_pd(), Clip4(head_cmd, minus_quarter_pi, quarter_pi));
    const __m256d rate = _mm256_mul_pd(kp_head, WrapToPi4(_mm256_sub_pd(head_ref, hv)));
    const __m256d slip = Sleef_asind4_u10(Clip4(_mm256_mul_pd(_mm256_div_pd(half_len, nz), rate), minus_one, one));
    const __m256d steer = Sleef_atand4_u10(_mm256_mul_pd(two, Sleef_tand4_u10(slip)));
    _mm256_storeu_pd(&p.o1[k], Clip4(steer, min_st, max_st));
  }
  for (std::size_t j = 0; j < p.idx.size(); ++j) out[p.idx[j]] = p.o1[j];
}

void BicycleRates(double half_length, int n, const double* steering, const double* heading, const double* speed,
                  double* vx, double* vy, double* w) {
  Pack& p = Scratch();
  for (int i = 0; i < n; ++i) {
    if (steering[i] == 0 && heading[i] == 0) {
      vx[i] = speed[i];
      vy[i] = speed[i] * 0.0;
      w[i] = speed[i] * 0.0 / half_length;
    } else {
      p.idx.push_back(i);
      p.a.push_back(steering[i]);
      p.b.push_back(heading[i]);
      p.c.push_back(speed[i]);
    }
  }
  if (p.idx.empty()) return;
  p.Pad();
  const __m256d half = _mm256_set1_pd(0.5), half_len = _mm256_set1_pd(half_length);
  for (int k = 0; k < p.Size4(); k += 4) {
    const __m256d sv = _mm256_loadu_pd(&p.a[k]), hv = _mm256_loadu_pd(&p.b[k]), vv = _mm256_loadu_pd(&p.c[k]);
    const __m256d beta = Sleef_atand4_u10(_mm256_mul_pd(half, Sleef_tand4_u10(sv)));
    const Sleef___m256d_2 cs = Sleef_sincosd4_u10(_mm256_add_pd(hv, beta));
    _mm256_storeu_pd(&p.o1[k], _mm256_mul_pd(vv, cs.y));
    _mm256_storeu_pd(&p.o2[k], _mm256_mul_pd(vv, cs.x));
    _mm256_storeu_pd(&p.o3[k], _mm256_div_pd(_mm256_mul_pd(vv, Sleef_sind4_u10(beta)), half_len));
  }
  for (std::size_t j = 0; j < p.idx.size(); ++j) {
    vx[p.idx[j]] = p.o1[j];
    vy[p.idx[j]] = p.o2[j];
    w[p.idx[j]] = p.o3[j];
  }
}

void SinCos(int n, const double* heading, double* c, double* s) {
  Pack& p = Scratch();
  for (int i = 0; i < n; ++i) {
    if (heading[i] == 0) {
      c[i] = 1.0;
      s[i] = heading[i];
    } else {
      p.idx.push_back(i);
      p.a.push_back(heading[i]);
    }
  }
  if (p.idx.empty()) return;
  p.Pad();
  for (int k = 0; k < p.Size4(); k += 4) {
    const Sleef___m256d_2 cs = Sleef_sincosd4_u10(_mm256_loadu_pd(&p.a[k]));
    _mm256_storeu_pd(&p.o1[k], cs.y);
    _mm256_storeu_pd(&p.o2[k], cs.x);
  }
  for (std::size_t j = 0; j < p.idx.size(); ++j) {
    c[p.idx[j]] = p.o1[j];
    s[p.idx[j]] = p.o2[j];
  }
}

void FreeRoad(double comfort_acc, int n, const double* speed, const double* v0, const double* delta, double* out) {
  const __m256d a = _mm256_set1_pd(comfort_acc), one = _mm256_set1_pd(1.0), zero = _mm256_setzero_pd();
  int i = 0;
  for (; i + 4 <= n; i += 4) {
    const __m256d ratio = _mm256_div_pd(_mm256_max_pd(_mm256_loadu_pd(speed + i), zero),
                                        Abs4(NotZero4(_mm256_loadu_pd(v0 + i))));
    const __m256d pw = Sleef_powd4_u10(ratio, _mm256_loadu_pd(delta + i));
    _mm256_storeu_pd(out + i, _mm256_mul_pd(a, _mm256_sub_pd(one, pw)));
  }
  for (; i < n; ++i) out[i] = comfort_acc * (1 - std::pow(std::max(speed[i], 0.0) / std::abs(NotZero(v0[i])), delta[i]));
}

}  // namespace sratrl::sim::avx2
