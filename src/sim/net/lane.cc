#include "sratrl/sim/net/lane.h"

#include <cmath>
#include <numbers>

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

}  // namespace

double Norm2(Vec2 v) { return std::sqrt(Dot2(v, v)); }

Lane StraightLane(Vec2 start, Vec2 end, const LaneOptions& o) {
  Lane l;
  l.shape = LaneShape::kStraight;
  l.width = o.width;
  l.line_types = o.line_types;
  l.forbidden = o.forbidden;
  l.speed_limit = o.speed_limit;
  l.priority = o.priority;
  l.start = start;
  l.end = end;
  l.heading = std::atan2(end.y - start.y, end.x - start.x);
  const Vec2 d = Sub(end, start);
  l.length = Norm2(d);
  l.direction = {d.x / l.length, d.y / l.length};
  l.direction_lateral = {-l.direction.y, l.direction.x};
  return l;
}

Lane SineLane(Vec2 start, Vec2 end, double amplitude, double pulsation, double phase, const LaneOptions& o) {
  Lane l = StraightLane(start, end, o);
  l.shape = LaneShape::kSine;
  l.amplitude = amplitude;
  l.pulsation = pulsation;
  l.phase = phase;
  return l;
}

Lane CircularLane(Vec2 center, double radius, double start_phase, double end_phase, bool clockwise,
                  const LaneOptions& o) {
  Lane l;
  l.shape = LaneShape::kCircular;
  l.width = o.width;
  l.line_types = o.line_types;
  l.forbidden = o.forbidden;
  l.speed_limit = o.speed_limit;
  l.priority = o.priority;
  l.center = center;
  l.radius = radius;
  l.start_phase = start_phase;
  l.end_phase = end_phase;
  l.clockwise = clockwise;
  l.dir = clockwise ? 1 : -1;
  l.length = radius * (end_phase - start_phase) * l.dir;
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

LaneCoords LocalCoordinates(const Lane& l, Vec2 p) {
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

}  // namespace sratrl::sim::net
