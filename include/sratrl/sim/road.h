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

/// RoadNetwork.get_closest_lane_index: argmin of distance_with_heading (ties to the lower id).
[[nodiscard]] int ClosestLane(const RoadParams& road, double x, double y, double heading);

}  // namespace sratrl::sim
