#include "sratrl/sim/net/lane.h"

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "sratrl/sim/numeric.h"

namespace sratrl::sim::net {
namespace {

Vec2 Sub(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }

// StraightLane.position: start + s * d + r * d_lat, elementwise left to right as numpy evaluates it.
Vec2 StraightPosition(const Lane& l, double s, double r) {
  return {l.start.x + s * l.direction.x + r * l.direction_lateral.x,
          l.start.y + s * l.direction.y + r * l.direction_lateral.y};
}

LaneCoords StraightLocal(const Lane& l, Vec2 p) {
  const Vec2 delta = Sub(p, l.start);
  return {Dot2(delta, l.direction), Dot2(delta, l.direction_lateral)};
}

void SetOptions(Lane& l, const LaneOptions& o) {
  l.width = o.width;
  l.line_types = o.line_types;
  l.forbidden = o.forbidden;
  l.speed_limit = o.speed_limit;
  l.priority = o.priority;
}

// Box of the given points, inflated by 1e-6 m (far above the rounding of any coordinate here, ~1e-13 m).
void SetBox(Lane& l, const std::vector<Vec2>& points, double reach) {
  l.box_min = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  l.box_max = {-l.box_min.x, -l.box_min.y};
  for (const Vec2 q : points) {
    l.box_min = {std::min(l.box_min.x, q.x), std::min(l.box_min.y, q.y)};
    l.box_max = {std::max(l.box_max.x, q.x), std::max(l.box_max.y, q.y)};
  }
  l.box_min = {l.box_min.x - 1e-6, l.box_min.y - 1e-6};
  l.box_max = {l.box_max.x + 1e-6, l.box_max.y + 1e-6};
  l.box_reach = reach;
}

}  // namespace

double Norm2(Vec2 v) { return std::sqrt(Dot2(v, v)); }

Lane StraightLane(Vec2 start, Vec2 end, const LaneOptions& o) {
  Lane l;
  l.shape = LaneShape::kStraight;
  SetOptions(l, o);
  l.start = start;
  l.end = end;
  l.heading = std::atan2(end.y - start.y, end.x - start.x);
  const Vec2 d = Sub(end, start);
  l.length = Norm2(d);
  l.direction = {d.x / l.length, d.y / l.length};
  l.direction_lateral = {-l.direction.y, l.direction.x};
  SetBox(l, {start, end}, l.width / 2 + kLaneVehicleLength);
  return l;
}

Lane SineLane(Vec2 start, Vec2 end, double amplitude, double pulsation, double phase, const LaneOptions& o) {
  Lane l = StraightLane(start, end, o);
  l.shape = LaneShape::kSine;
  l.amplitude = amplitude;
  l.pulsation = pulsation;
  l.phase = phase;
  // The band start/end +- |A| along the normal; its ends extended by 5 m of curve (slope at most |A w|).
  const double a = std::abs(amplitude);
  const Vec2 n{l.direction_lateral.x * a, l.direction_lateral.y * a};
  SetBox(l, {{start.x + n.x, start.y + n.y}, {start.x - n.x, start.y - n.y}, {end.x + n.x, end.y + n.y},
             {end.x - n.x, end.y - n.y}},
         l.width / 2 + kLaneVehicleLength * std::sqrt(1 + (a * pulsation) * (a * pulsation)) + 1e-6);
  return l;
}

Lane CircularLane(Vec2 center, double radius, double start_phase, double end_phase, bool clockwise,
                  const LaneOptions& o) {
  Lane l;
  l.shape = LaneShape::kCircular;
  SetOptions(l, o);
  l.center = center;
  l.radius = radius;
  l.start_phase = start_phase;
  l.end_phase = end_phase;
  l.clockwise = clockwise;
  l.dir = clockwise ? 1 : -1;
  l.length = radius * (end_phase - start_phase) * l.dir;
  // The arc's end points and every axis extreme the arc sweeps.
  const double lo = std::min(start_phase, end_phase), hi = std::max(start_phase, end_phase);
  std::vector<Vec2> points = {{center.x + radius * std::cos(start_phase), center.y + radius * std::sin(start_phase)},
                              {center.x + radius * std::cos(end_phase), center.y + radius * std::sin(end_phase)}};
  for (int k = static_cast<int>(std::floor(lo / (std::numbers::pi / 2))) - 1;
       k <= static_cast<int>(std::ceil(hi / (std::numbers::pi / 2))) + 1; ++k) {
    const double phi = k * (std::numbers::pi / 2);
    if (phi < lo || phi > hi) continue;
    points.push_back({center.x + radius * std::round(std::cos(phi)), center.y + radius * std::round(std::sin(phi))});
  }
  SetBox(l, points, l.width / 2 + kLaneVehicleLength);  // (an arc's 5 m extension: its chord is shorter)
  return l;
}

Vec2 LanePosition(const Lane& l, double s, double r) {
  switch (l.shape) {
    case LaneShape::kStraight: return StraightPosition(l, s, r);
    case LaneShape::kSine: return StraightPosition(l, s, r + l.amplitude * std::sin(l.pulsation * s + l.phase));
    case LaneShape::kCircular: {
      const double phi = l.dir * s / l.radius + l.start_phase;
      const double k = l.radius - r * l.dir;
      return {l.center.x + k * std::cos(phi), l.center.y + k * std::sin(phi)};
    }
  }
  return {};
}

LaneCoords CurvedLocalCoordinates(const Lane& l, Vec2 p) {
  switch (l.shape) {
    case LaneShape::kStraight: return StraightLocal(l, p);
    case LaneShape::kSine: {
      LaneCoords c = StraightLocal(l, p);
      c.r = c.r - l.amplitude * std::sin(l.pulsation * c.s + l.phase);
      return c;
    }
    case LaneShape::kCircular: {
      const Vec2 delta = Sub(p, l.center);
      double phi = std::atan2(delta.y, delta.x);
      phi = l.start_phase + WrapToPi(phi - l.start_phase);
      const double rho = Norm2(delta);
      return {l.dir * (phi - l.start_phase) * l.radius, l.dir * (l.radius - rho)};
    }
  }
  return {};
}

double HeadingAt(const Lane& l, double s) {
  switch (l.shape) {
    case LaneShape::kStraight: return l.heading;
    case LaneShape::kSine: return l.heading + std::atan(l.amplitude * l.pulsation * std::cos(l.pulsation * s + l.phase));
    case LaneShape::kCircular: {
      const double phi = l.dir * s / l.radius + l.start_phase;
      return phi + std::numbers::pi / 2 * l.dir;
    }
  }
  return 0;
}

bool IsReachableFrom(const Lane& l, Vec2 p) {
  if (l.forbidden) return false;
  const LaneCoords c = LocalCoordinates(l, p);
  return std::abs(c.r) <= 2 * l.width && 0 <= c.s && c.s < l.length + kLaneVehicleLength;
}

double Distance(const Lane& l, Vec2 p) {
  const LaneCoords c = LocalCoordinates(l, p);
  return std::abs(c.r) + std::max(c.s - l.length, 0.0) + std::max(0 - c.s, 0.0);
}

double DistanceWithHeading(const Lane& l, Vec2 p, double heading) {
  const LaneCoords c = LocalCoordinates(l, p);
  const double angle = std::abs(WrapToPi(heading - HeadingAt(l, c.s)));
  return std::abs(c.r) + std::max(c.s - l.length, 0.0) + std::max(0 - c.s, 0.0) + 1.0 * angle;
}

double LaneDistanceLowerBound(const Lane& l, Vec2 p) {
  switch (l.shape) {
    case LaneShape::kStraight: return Distance(l, p);
    case LaneShape::kSine: {
      const LaneCoords c = StraightLocal(l, p);  // s is the sine lane's own; r before the sine offset
      const double a = std::abs(l.amplitude);
      const double r_lb = std::abs(c.r) - a - 1e-9 * (std::abs(c.r) + a) - 1e-300;
      return r_lb + std::max(c.s - l.length, 0.0) + std::max(0 - c.s, 0.0);
    }
    case LaneShape::kCircular: {
      const Vec2 delta = Sub(p, l.center);
      return std::abs(l.dir * (l.radius - Norm2(delta)));
    }
  }
  return 0;
}

bool CurvedMaybeOnLane(const Lane& l, Vec2 p, double margin) {
  const double reach = l.box_reach + margin;
  if (LaneBoxDistanceSq(l, p) > reach * reach) return false;
  const double half = l.width / 2 + margin;
  switch (l.shape) {
    case LaneShape::kStraight: return true;
    case LaneShape::kSine: {
      const LaneCoords c = StraightLocal(l, p);
      if (!(-kLaneVehicleLength <= c.s && c.s < l.length + kLaneVehicleLength)) return false;
      const double a = std::abs(l.amplitude);
      return !(std::abs(c.r) - a - 1e-9 * (std::abs(c.r) + a) - 1e-300 > half);
    }
    case LaneShape::kCircular: {
      const Vec2 delta = Sub(p, l.center);
      return !(std::abs(l.dir * (l.radius - Norm2(delta))) > half);
    }
  }
  return true;
}

}  // namespace sratrl::sim::net
