// The per-frame transcendental math, batched over vehicles. Two implementations with one contract:
// `exact` calls glibc per element (bit-identical with highway-env run on glibc libm); `simd` evaluates 4 vehicles at
// once with SLEEF's 1-ulp AVX2 functions (differences ~1e-15, far inside the 1e-9 parity tolerance).
#pragma once

#include "sratrl/sim/params.h"

namespace sratrl::sim {

/// Steering command toward lateral offset r[i] (spec §4.2) for n vehicles.
void BatchSteering(bool exact, const ControllerParams& c, double half_length, int n, const double* r,
                   const double* heading, const double* speed, double* steering_out);

/// Bicycle increments for n vehicles: dx, dy (before * dt), heading rate (before * dt), spec §3.
/// Outputs: vx = v cos(h + beta), vy = v sin(h + beta), w = v sin(beta) / half_length.
void BatchBicycleRates(bool exact, double half_length, int n, const double* steering, const double* heading,
                       const double* speed, double* vx, double* vy, double* w);

/// cos and sin of n headings.
void BatchSinCos(bool exact, int n, const double* heading, double* cos_out, double* sin_out);

/// IDM free-road term a (1 - (max(v,0)/|nz(v0)|)^delta) for n vehicles.
void BatchFreeRoad(bool exact, double comfort_acc, int n, const double* speed, const double* v0, const double* delta,
                   double* out);

/// Whether this process can run the SIMD kernels (AVX2); otherwise `simd` falls back to `exact`.
[[nodiscard]] bool SimdAvailable();

}  // namespace sratrl::sim
