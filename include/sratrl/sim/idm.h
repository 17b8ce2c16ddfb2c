// Intelligent Driver Model as highway-env computes it (spec §5.3): centre-to-centre gap, no max(0, .) on the
// desired gap, the target speed clipped to the lane's speed limit.
#pragma once

#include <cmath>

#include "sratrl/sim/numeric.h"
#include "sratrl/sim/params.h"

namespace sratrl::sim {

/// 2 sqrt(a b) of the desired gap (hot paths compute it once: a sqrt per call costs ~5 % of a frame).
[[nodiscard]] inline double IdmTwoSqrtAb(const IdmParams& p) {
  return 2 * std::sqrt(-p.comfort_acc_max * p.comfort_acc_min);
}

/// IdmDesiredGap with two_sqrt_ab = IdmTwoSqrtAb(p) given.
[[nodiscard]] inline double IdmDesiredGap(const IdmParams& p, double two_sqrt_ab, double speed, double closing_speed) {
  return (p.distance_wanted + speed * p.time_wanted) + (speed * closing_speed) / two_sqrt_ab;
}

/// Desired gap d* = d0 + v T + v dv / (2 sqrt(a b)), with dv the closing speed projected on the follower's heading.
[[nodiscard]] inline double IdmDesiredGap(const IdmParams& p, double speed, double closing_speed) {
  return IdmDesiredGap(p, IdmTwoSqrtAb(p), speed, closing_speed);
}

/// The IDM target speed after the lane speed-limit clip.
[[nodiscard]] inline double IdmClippedTargetSpeed(double target_speed, double speed_limit) {
  return Clip(target_speed, 0.0, speed_limit);
}

/// Free-road term a (1 - (max(v, 0) / |v0|)^delta); v0 already clipped.
[[nodiscard]] inline double IdmFreeRoad(const IdmParams& p, double delta, double speed, double v0) {
  return p.comfort_acc_max * (1 - std::pow(std::max(speed, 0.0) / std::abs(NotZero(v0)), delta));
}

/// Interaction term a (d* / d)^2 that is subtracted when there is a leader at centre distance `gap`.
/// highway-env squares with libm's pow, which is not always the correctly rounded q * q; `libm_pow` keeps that.
[[nodiscard]] inline double IdmInteraction(const IdmParams& p, double desired_gap, double gap, bool libm_pow = true) {
  const double q = desired_gap / NotZero(gap);
  return p.comfort_acc_max * (libm_pow ? LibmPow(q, 2.0) : q * q);
}

/// Full IDM acceleration (unclipped). `has_front` false means a free road.
[[nodiscard]] inline double IdmAcceleration(const IdmParams& p, double delta, double speed, double v0, bool has_front,
                                            double gap, double desired_gap, bool libm_pow = true) {
  double acc = IdmFreeRoad(p, delta, speed, v0);
  if (has_front) acc -= IdmInteraction(p, desired_gap, gap, libm_pow);
  return acc;
}

}  // namespace sratrl::sim
