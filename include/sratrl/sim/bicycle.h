// Kinematic bicycle step of highway-env's Vehicle.step (spec §3): forward Euler, slip angle at the centre of
// gravity, acceleration limited only once the speed is outside [min_speed, max_speed].
#pragma once

#include <cmath>

#include "sratrl/sim/params.h"

namespace sratrl::sim {

struct KinematicState {
  double x = 0, y = 0, heading = 0, speed = 0;
};

/// clip_actions' speed guard on the acceleration.
[[nodiscard]] inline double LimitAcceleration(const BodyParams& b, double speed, double acc) {
  if (speed > b.max_speed) return std::min(acc, 1.0 * (b.max_speed - speed));
  if (speed < b.min_speed) return std::max(acc, 1.0 * (b.min_speed - speed));
  return acc;
}

/// One step with already-limited commands (glibc math).
[[nodiscard]] inline KinematicState BicycleStep(const BodyParams& b, const KinematicState& s, double steering,
                                                double acc, double dt) {
  const double beta = std::atan(1.0 / 2 * std::tan(steering));
  KinematicState n = s;
  n.x = s.x + s.speed * std::cos(s.heading + beta) * dt;
  n.y = s.y + s.speed * std::sin(s.heading + beta) * dt;
  n.heading = s.heading + s.speed * std::sin(beta) / (b.length / 2) * dt;
  n.speed = s.speed + acc * dt;
  return n;
}

}  // namespace sratrl::sim
