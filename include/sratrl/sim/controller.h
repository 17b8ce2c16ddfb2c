// Low-level controllers of ControlledVehicle / MDPVehicle (spec §4).
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "sratrl/sim/numeric.h"
#include "sratrl/sim/params.h"

namespace sratrl::sim {

/// Steering toward a straight lane: r is the lateral offset from the target lane centre.
/// Math functions are the caller's (glibc for bit parity; a SIMD library in the batch kernels).
/// `lane_heading` is the target lane's heading a pursuit distance ahead (0 on highway-v0's straight lanes).
[[nodiscard]] inline double SteeringControl(const ControllerParams& c, double half_length, double r, double heading,
                                            double speed, double lane_heading = 0.0) {
  const double kp_lateral = 1 / c.tau_lateral;
  const double kp_heading = 1 / c.tau_heading;
  const double lateral_speed_cmd = -kp_lateral * r;
  const double heading_cmd = std::asin(Clip(lateral_speed_cmd / NotZero(speed), -1, 1));
  const double heading_ref = lane_heading + Clip(heading_cmd, -std::numbers::pi / 4, std::numbers::pi / 4);
  const double heading_rate_cmd = kp_heading * WrapToPi(heading_ref - heading);
  const double slip = std::asin(Clip(half_length / NotZero(speed) * heading_rate_cmd, -1, 1));
  const double steering = std::atan(2 * std::tan(slip));
  return Clip(steering, -c.max_steering, c.max_steering);
}

/// Below this magnitude glibc's (and SLEEF's) sin, tan, asin and atan return their argument and cos returns 1.
inline constexpr double kSmallAngle = 0x1p-30;

/// SteeringControl for a car (almost) on its lane centre and heading: when every angle involved is below kSmallAngle
/// the transcendental functions are identities, so the result is computed exactly without them. Returns false
/// (and leaves the outputs alone) otherwise. half_tan = tan(steering) / 2 = the slip tangent.
[[nodiscard]] inline bool SmallAngleSteering(const ControllerParams& c, double half_length, double r, double heading,
                                             double speed, double* steering, double* half_tan) {
  if (r == 0 && heading == 0) {  // on the lane centre, heading straight: every intermediate value is 0
    *steering = 0.0;
    *half_tan = 0.0;
    return true;
  }
  if (!(std::abs(heading) < kSmallAngle)) return false;
  const double nz = NotZero(speed);
  const double heading_cmd = -(1 / c.tau_lateral) * r / nz;  // asin(u) = u
  if (!(std::abs(heading_cmd) < kSmallAngle)) return false;
  const double heading_rate_cmd = (1 / c.tau_heading) * WrapToPi((0.0 + heading_cmd) - heading);
  const double z = half_length / nz * heading_rate_cmd;  // slip = asin(z) = z
  if (!(std::abs(z) < kSmallAngle / 2)) return false;
  *steering = 2 * z;  // atan(2 tan(z)) = 2 z
  *half_tan = z;
  return true;
}

/// Proportional speed tracking; not clipped (the ego's acceleration is unbounded in highway-env).
[[nodiscard]] inline double SpeedControl(const ControllerParams& c, double target_speed, double speed) {
  return (1 / c.tau_acc) * (target_speed - speed);
}

/// MDPVehicle.speed_to_index with round-half-to-even (a single target speed always gives index 0).
[[nodiscard]] inline int SpeedToIndex(const std::vector<double>& ts, double speed) {
  const int last = static_cast<int>(ts.size()) - 1;
  if (last <= 0) return 0;
  const double x = (speed - ts.front()) / (ts.back() - ts.front()) * static_cast<double>(last);
  if (std::isnan(x)) return 0;  // (a NaN speed: no index; the cast would be undefined)
  return static_cast<int>(Clip(std::nearbyint(x), 0, last));
}
[[nodiscard]] inline int SpeedToIndex(const EgoParams& e, double speed) { return SpeedToIndex(e.target_speeds, speed); }

/// The discrete meta-actions, in highway-env's DiscreteMetaAction order.
enum class MetaAction : std::int8_t { kLaneLeft = 0, kIdle = 1, kLaneRight = 2, kFaster = 3, kSlower = 4 };
inline constexpr int kNumMetaActions = 5;

}  // namespace sratrl::sim
