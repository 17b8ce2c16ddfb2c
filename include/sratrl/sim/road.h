// Straight multi-lane road geometry (highway-env StraightLane on straight_road_network).
#pragma once

#include <cmath>

#include "sratrl/sim/params.h"

namespace sratrl::sim {

/// Longitudinal margin used by on_lane (AbstractLane.VEHICLE_LENGTH).
inline constexpr double kLaneVehicleLength = 5.0;

[[nodiscard]] inline double LaneCenterY(const RoadParams& road, int lane) { return road.lane_width * lane; }

/// Lateral coordinate r of (x, y) in lane `lane`.
[[nodiscard]] inline double LaneLateral(const RoadParams& road, int lane, double y) {
  return y - LaneCenterY(road, lane);
}

/// StraightLane.on_lane with margin: |r| <= width/2 + margin and -5 <= s < length + 5.
[[nodiscard]] inline bool OnLane(const RoadParams& road, int lane, double x, double y, double margin) {
  const double r = LaneLateral(road, lane, y);
  return std::abs(r) <= road.lane_width / 2 + margin && -kLaneVehicleLength <= x &&
         x < road.length + kLaneVehicleLength;
}

/// StraightLane.is_reachable_from: |r| <= 2 * width and 0 <= s < length + 5.
[[nodiscard]] inline bool IsReachableFrom(const RoadParams& road, int lane, double x, double y) {
  return std::abs(LaneLateral(road, lane, y)) <= 2 * road.lane_width && 0 <= x && x < road.length + kLaneVehicleLength;
}

/// ClosestLane away from the easy case: compares the two candidate lanes, with the full expression near a tie.
[[nodiscard]] int ClosestLaneSearch(const RoadParams& road, double x, double y, double heading);

/// RoadNetwork.get_closest_lane_index: argmin of distance_with_heading (ties to the lower id). A car on the road
/// within 0.45 lane widths of a lane centre is in that lane whatever the heading term (the common case, inline).
[[nodiscard]] inline int ClosestLane(const RoadParams& road, double x, double y, double heading) {
  // Range-checked before the cast: a scripted (replayed) pose may lie anywhere, and a cast out of int's range is UB.
  const double q = y / road.lane_width + 0.5;
  if (q >= 0 && q < road.lanes) {
    const int k = static_cast<int>(q);
    if (std::abs(LaneLateral(road, k, y)) < 0.45 * road.lane_width && x >= 0 && x <= road.length) return k;
  }
  return ClosestLaneSearch(road, x, y, heading);
}

}  // namespace sratrl::sim
