// highway-env's lanes of any geometry (road/lane.py; shared/docs/family-spec.md §1.2): straight, sine and circular,
// with their coordinate functions evaluated in numpy's order, and the predicates every vehicle law asks of a lane.
// One small value type for all three shapes (a switch, no virtual call: a closest-lane search asks every lane of
// the network for every vehicle and frame).
#pragma once

#include <array>
#include <algorithm>
#include <cmath>

#include "sratrl/sim/collision.h"

namespace sratrl::sim::net {

enum class LaneShape { kStraight, kSine, kCircular };

/// highway-env's LineType (rendering only).
enum class LineType { kNone = 0, kStriped = 1, kContinuous = 2, kContinuousLine = 3 };

/// highway-env's AbstractLane.VEHICLE_LENGTH: the margin of on_lane, is_reachable_from and after_end.
inline constexpr double kLaneVehicleLength = 5;

struct Lane {
  LaneShape shape = LaneShape::kStraight;
  double width = 4, speed_limit = 20, length = 0;
  bool forbidden = false;
  int priority = 0;
  std::array<LineType, 2> line_types{LineType::kStriped, LineType::kStriped};
  // Straight and sine: start, end, unit direction, its left normal and the constant heading atan2(dy, dx).
  Vec2 start, end, direction, direction_lateral;
  double heading = 0;
  double amplitude = 0, pulsation = 0, phase = 0;  // sine: r += A sin(w s + phi)
  // Circular: centre, radius, phases, and dir = +1 clockwise / -1 counter-clockwise (highway-env's "direction").
  Vec2 center;
  double radius = 0, start_phase = 0, end_phase = 0, dir = 1;
  bool clockwise = true;
  // An axis-aligned box around the centreline (a sine lane's: around its band of +-amplitude), slightly inflated:
  // no lane distance is below the Euclidean distance from the point to this box (the searches' exact cull).
  Vec2 box_min, box_max;
  double box_reach = 0;  // how far beyond the box on_lane(margin 0) can still hold: w/2 + its 5 m end allowance
};

struct LaneOptions {
  double width = 4;
  std::array<LineType, 2> line_types{LineType::kStriped, LineType::kStriped};
  bool forbidden = false;
  double speed_limit = 20;
  int priority = 0;
};

[[nodiscard]] Lane StraightLane(Vec2 start, Vec2 end, const LaneOptions& o = {});
[[nodiscard]] Lane SineLane(Vec2 start, Vec2 end, double amplitude, double pulsation, double phase,
                            const LaneOptions& o = {});
[[nodiscard]] Lane CircularLane(Vec2 center, double radius, double start_phase, double end_phase, bool clockwise,
                                const LaneOptions& o = {});

/// numpy's 2-element dot through the reference BLAS ddot: (0 + a0 b0) + a1 b1 (so -0 sums to +0).
[[nodiscard]] inline double Dot2(Vec2 a, Vec2 b) { return (0.0 + a.x * b.x) + a.y * b.y; }
/// np.linalg.norm of a 2-vector: sqrt(dot(v, v)), not hypot.
[[nodiscard]] double Norm2(Vec2 v);

struct LaneCoords {
  double s = 0, r = 0;  // longitudinal, lateral
};

[[nodiscard]] Vec2 LanePosition(const Lane& l, double s, double r);
[[nodiscard]] LaneCoords CurvedLocalCoordinates(const Lane& l, Vec2 p);
[[nodiscard]] inline LaneCoords LocalCoordinates(const Lane& l, Vec2 p) {
  if (l.shape != LaneShape::kStraight) return CurvedLocalCoordinates(l, p);
  const Vec2 delta{p.x - l.start.x, p.y - l.start.y};  // (the straight lane's, inline: the most frequent call)
  return {Dot2(delta, l.direction), Dot2(delta, l.direction_lateral)};
}
/// The lane heading at s (a circular lane's is not wrapped).
[[nodiscard]] double HeadingAt(const Lane& l, double s);

[[nodiscard]] inline bool OnLane(const Lane& l, LaneCoords c, double margin = 0) {
  return std::abs(c.r) <= l.width / 2 + margin && -kLaneVehicleLength <= c.s && c.s < l.length + kLaneVehicleLength;
}
[[nodiscard]] bool IsReachableFrom(const Lane& l, Vec2 p);
/// s > length - 2.5 (highway-env recomputes s when the given one is 0, to the same value).
[[nodiscard]] inline bool AfterEnd(const Lane& l, double s) { return s > l.length - kLaneVehicleLength / 2; }
[[nodiscard]] double Distance(const Lane& l, Vec2 p);
/// distance + |wrap_to_pi(heading - heading_at(s))|: what the closest-lane search minimises.
[[nodiscard]] double DistanceWithHeading(const Lane& l, Vec2 p, double heading);
/// A value never above DistanceWithHeading(l, p, any heading), in floating point, without its trigonometry: a
/// straight lane's distance, a circular lane's |R - |p - c||, a sine lane's straight lateral offset less the
/// amplitude (with a relative margin for the rounding). Lets a search skip lanes exactly.
[[nodiscard]] double LaneDistanceLowerBound(const Lane& l, Vec2 p);
/// Squared Euclidean distance from p to the lane's box (0 inside it).
[[nodiscard]] inline double LaneBoxDistanceSq(const Lane& l, Vec2 p) {
  const double dx = std::max(std::max(l.box_min.x - p.x, p.x - l.box_max.x), 0.0);
  const double dy = std::max(std::max(l.box_min.y - p.y, p.y - l.box_max.y), 0.0);
  return dx * dx + dy * dy;
}
[[nodiscard]] bool CurvedMaybeOnLane(const Lane& l, Vec2 p, double margin);
/// Whether OnLane(l, LocalCoordinates(l, p), margin) can hold, decided without trigonometry where the box, the
/// lateral offset or s alone rule it out (the same expressions as LocalCoordinates). True means: compute it.
[[nodiscard]] inline bool MaybeOnLane(const Lane& l, Vec2 p, double margin) {
  if (l.shape == LaneShape::kStraight) return true;  // (its coordinates are cheap: the caller computes them)
  return CurvedMaybeOnLane(l, p, margin);
}

}  // namespace sratrl::sim::net
