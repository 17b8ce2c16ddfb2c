// Separating-axis collision test with a swept interval (highway-env utils.are_polygons_intersecting, spec §6.2).
#pragma once

#include <array>

namespace sratrl::sim {

struct Vec2 {
  double x = 0, y = 0;
};

/// A vehicle's rectangle as 5 points (the first repeated), rotated by heading and translated.
using Polygon = std::array<Vec2, 5>;

[[nodiscard]] Polygon VehiclePolygon(double x, double y, double cos_h, double sin_h, double length, double width);

struct CollisionResult {
  bool intersecting = false;
  bool will_intersect = false;
  Vec2 translation;  // valid when will_intersect
};

/// One car's pose, speed, direction vector (cos h, sin h as the polygon is built from) and body size.
struct CarPose {
  double x = 0, y = 0, cos_h = 1, sin_h = 0, speed = 0;
  double length = 5, width = 2;
};

/// A cheap exact cull: true only when a's lateral edge normal, one of the SAT's axes, separates the two rectangles
/// now and after the sweep by more than 1e-6 m, so ArePolygonsIntersecting(a, b, ...) would report neither overlap
/// nor impact. False means nothing (run the SAT).
[[nodiscard]] bool SeparatedAlongLateralAxis(const CarPose& a, const CarPose& b, double dt);

/// Whether a and b overlap now, and whether they will within one step given their displacements.
[[nodiscard]] CollisionResult ArePolygonsIntersecting(const Polygon& a, const Polygon& b, Vec2 disp_a, Vec2 disp_b);

}  // namespace sratrl::sim
