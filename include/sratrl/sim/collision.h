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

/// Whether a and b overlap now, and whether they will within one step given their displacements.
[[nodiscard]] CollisionResult ArePolygonsIntersecting(const Polygon& a, const Polygon& b, Vec2 disp_a, Vec2 disp_b);

}  // namespace sratrl::sim
