// The per-frame transcendental math, batched over vehicles. Two implementations with one contract:
// `exact` calls glibc per element (bit-identical with highway-env run on glibc libm); `simd` evaluates 4 vehicles at
// once with SLEEF AVX2 functions (a few ulp; trajectories differ by ~1e-13, far inside the 1e-9 tolerance).
#pragma once

#include "sratrl/sim/idm.h"
#include "sratrl/sim/params.h"

namespace sratrl::sim {

/// Steering command toward lateral offset r[i] (spec §4.2) for n vehicles. The simd form also returns
/// half_tan[i] = tan(beta) = tan(steering) / 2, the slip tangent the bicycle step needs (exact form: untouched).
void BatchSteering(bool exact, const ControllerParams& c, double half_length, int n, const double* r,
                   const double* heading, const double* speed, double* steering_out, double* half_tan_out);

/// Bicycle rates for n vehicles (spec §3): vx = v cos(h + beta), vy = v sin(h + beta), w = v sin(beta) / half_length
/// with beta = atan(tan(steering) / 2). The exact form evaluates that with glibc from steering and heading; the simd
/// form uses the identities cos(h + beta) = cos h cos beta - sin h sin beta (and sin likewise) with cos beta =
/// 1 / sqrt(1 + half_tan^2), from half_tan and the cached cos h, sin h: no transcendental calls at all.
struct BicycleInputs {
  const double* steering;
  const double* half_tan;
  const double* heading;
  const double* cos_h;
  const double* sin_h;
  const double* speed;
};
void BatchBicycleRates(bool exact, double half_length, int n, const BicycleInputs& in, double* vx, double* vy,
                       double* w);

/// cos and sin of the headings listed in idx (n of them).
void BatchSinCos(bool exact, int n, const int* idx, const double* heading, double* cos_out, double* sin_out);

/// IDM free-road term a (1 - (max(v,0)/|nz(v0)|)^delta) for n vehicles. The simd form also returns
/// log_ratio[i] = log(max(v,0)/|nz(v0)|), so MOBIL can raise it to another car's delta with one exp.
void BatchFreeRoad(bool exact, double comfort_acc, int n, const double* speed, const double* v0, const double* delta,
                   double* out, double* log_ratio);

/// IDM acceleration of each of n cars behind its own-lane leader front[i] (-1: a free road, out[i] = free_road[i]):
/// free_road[i] - a (d* / d)^2 with d* from the follower's heading (IdmDesiredGap with 2 sqrt(a b) given), exactly
/// the expression of World::IdmAccelerationOf. Cars with front[i] = -2 (unknown) are left to the caller; returns
/// whether there is any. The exact form squares with libm's pow as highway-env does, the simd form with q * q.
struct OwnLaneInputs {
  const int* front;
  const double* x;
  const double* speed;
  const double* cos_h;
  const double* sin_h;
  const double* free_road;
};
bool BatchOwnLaneIdm(bool exact, const IdmParams& p, double two_sqrt_ab, int n, const OwnLaneInputs& in, double* out);

/// BatchOwnLaneIdm for car i alone (front[i] = -2 is treated as a free road); libm_pow as in IdmInteraction.
[[nodiscard]] inline double OwnLaneIdmOne(const IdmParams& p, double two_sqrt_ab, const OwnLaneInputs& in, int i,
                                          bool libm_pow) {
  const int j = in.front[i];
  if (j < 0) return in.free_road[i];
  const double c = in.cos_h[i], s = in.sin_h[i], v = in.speed[i];
  const double dvx = v * c - in.speed[j] * in.cos_h[j], dvy = v * s - in.speed[j] * in.sin_h[j];
  return in.free_road[i] -
         IdmInteraction(p, IdmDesiredGap(p, two_sqrt_ab, v, dvx * c + dvy * s), in.x[j] - in.x[i], libm_pow);
}

/// Whether this process can run the SIMD kernels (AVX2); otherwise `simd` falls back to `exact`.
[[nodiscard]] bool SimdAvailable();

/// Whether the free-road kernel can take its AVX-512 form (identical results to the AVX2 form, 8 cars per exp).
[[nodiscard]] bool Avx512Available();

}  // namespace sratrl::sim
