#include "sratrl/sim/math_kernels.h"

#include <cmath>

#include "sratrl/sim/bicycle.h"
#include "sratrl/sim/controller.h"
#include "sratrl/sim/idm.h"
#include "sratrl/sim/math_kernels_isa.h"

namespace sratrl::sim {

bool SimdAvailable() {
  static const bool available = __builtin_cpu_supports("avx2");
  return available;
}

bool Avx512Available() {
  static const bool available = SimdAvailable() && __builtin_cpu_supports("avx512f");
  return available;
}

// The exact forms below evaluate highway-env's expressions with glibc, element by element; half_tan is not used.
void BatchSteering(bool exact, const ControllerParams& c, double half_length, int n, const double* r,
                   const double* heading, const double* speed, double* steering_out, double* half_tan_out) {
  if (!exact && SimdAvailable())
    return avx2::Steering(c, half_length, n, r, heading, speed, steering_out, half_tan_out);
  for (int i = 0; i < n; ++i) {
    double half_tan = 0;
    if (!SmallAngleSteering(c, half_length, r[i], heading[i], speed[i], &steering_out[i], &half_tan)) {
      steering_out[i] = SteeringControl(c, half_length, r[i], heading[i], speed[i]);
    }
  }
}

void BatchBicycleRates(bool exact, double half_length, int n, const BicycleInputs& in, double* vx, double* vy,
                       double* w) {
  if (!exact && SimdAvailable()) return avx2::BicycleRates(half_length, n, in, vx, vy, w);
  const double* steering = in.steering;
  const double* heading = in.heading;
  const double* speed = in.speed;
  for (int i = 0; i < n; ++i) {
    if (std::abs(steering[i]) < kSmallAngle && std::abs(heading[i]) < kSmallAngle) {
      // tan, atan, sin are identities and cos is 1 here: beta = steering / 2 exactly as glibc computes it.
      const double beta = 1.0 / 2 * steering[i];
      vx[i] = speed[i] * 1.0;
      vy[i] = speed[i] * (heading[i] + beta);
      w[i] = speed[i] * beta / half_length;
      continue;
    }
    const double beta = std::atan(1.0 / 2 * std::tan(steering[i]));
    vx[i] = speed[i] * std::cos(heading[i] + beta);
    vy[i] = speed[i] * std::sin(heading[i] + beta);
    w[i] = speed[i] * std::sin(beta) / half_length;
  }
}

void BatchSinCos(bool exact, int n, const int* idx, const double* heading, double* cos_out, double* sin_out) {
  if (!exact && SimdAvailable()) return avx2::SinCos(n, idx, heading, cos_out, sin_out);
  for (int k = 0; k < n; ++k) {
    const int i = idx[k];
    if (std::abs(heading[i]) < kSmallAngle) {  // sin h = h and cos h = 1 in double precision
      cos_out[i] = 1.0;
      sin_out[i] = heading[i];
    } else {
      cos_out[i] = std::cos(heading[i]);
      sin_out[i] = std::sin(heading[i]);
    }
  }
}

void BatchFreeRoad(bool exact, double comfort_acc, int n, const double* speed, const double* v0, const double* delta,
                   double* out, double* log_ratio) {
  if (!exact && Avx512Available()) return avx512::FreeRoad(comfort_acc, n, speed, v0, delta, out, log_ratio);
  if (!exact && SimdAvailable()) return avx2::FreeRoad(comfort_acc, n, speed, v0, delta, out, log_ratio);
  IdmParams p;
  p.comfort_acc_max = comfort_acc;
  for (int i = 0; i < n; ++i) out[i] = IdmFreeRoad(p, delta[i], speed[i], v0[i]);
}

bool BatchOwnLaneIdm(bool exact, const IdmParams& p, double two_sqrt_ab, int n, const OwnLaneInputs& in, double* out) {
  if (!exact && SimdAvailable()) return avx2::OwnLaneIdm(p, two_sqrt_ab, n, in, out);
  bool unknown = false;
  for (int i = 0; i < n; ++i) {
    unknown |= in.front[i] == -2;
    out[i] = OwnLaneIdmOne(p, two_sqrt_ab, in, i, true);
  }
  return unknown;
}

}  // namespace sratrl::sim
