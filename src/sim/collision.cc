#include "sratrl/sim/collision.h"

#include <cmath>
#include <limits>

namespace sratrl::sim {
namespace {

double Dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }

void Project(const Polygon& p, Vec2 axis, double* lo, double* hi) {
  *lo = *hi = Dot(p[0], axis);
  for (std::size_t i = 1; i < p.size(); ++i) {
    const double v = Dot(p[i], axis);
    if (v < *lo) *lo = v;
    if (v > *hi) *hi = v;
  }
}

double IntervalDistance(double min_a, double max_a, double min_b, double max_b) {
  return min_a < min_b ? min_b - max_a : min_a - max_b;
}

Vec2 Centre(const Polygon& p) {
  // NumPy's mean over the 4 corners: sequential sum, then divide.
  return {(((p[0].x + p[1].x) + p[2].x) + p[3].x) / 4, (((p[0].y + p[1].y) + p[2].y) + p[3].y) / 4};
}

}  // namespace

Polygon VehiclePolygon(double x, double y, double c, double s, double length, double width) {
  const std::array<Vec2, 4> corners = {Vec2{-length / 2, -width / 2}, Vec2{-length / 2, width / 2},
                                       Vec2{length / 2, width / 2}, Vec2{length / 2, -width / 2}};
  Polygon p;
  for (std::size_t i = 0; i < 4; ++i) {
    p[i] = {(c * corners[i].x + (-s) * corners[i].y) + x, (s * corners[i].x + c * corners[i].y) + y};
  }
  p[4] = p[0];
  return p;
}

bool SeparatedAlongLateralAxis(const CarPose& a, const CarPose& b, double dt) {
  // On a's lateral normal n = (-sin h_a, cos h_a) (its second edge's), a spans its centre +- W_a/2, b spans its
  // centre +- (W_b/2 |cos(h_b - h_a)| + L_b/2 |sin(h_b - h_a)|), and the sweep narrows the gap by at most |rel . n|. The 1e-6 m
  // margin is far above the rounding of the SAT's own arithmetic (~1e-11 m at x ~ 1e4 m).
  const double along = std::abs(-a.sin_h * (b.x - a.x) + a.cos_h * (b.y - a.y));
  const double half_b = b.width / 2 * std::abs(a.cos_h * b.cos_h + a.sin_h * b.sin_h) +
                        b.length / 2 * std::abs(a.cos_h * b.sin_h - a.sin_h * b.cos_h);
  const double rel_x = (a.speed * a.cos_h - b.speed * b.cos_h) * dt;
  const double rel_y = (a.speed * a.sin_h - b.speed * b.sin_h) * dt;
  const double sweep = std::abs(-a.sin_h * rel_x + a.cos_h * rel_y);
  return along - a.width / 2 - half_b - sweep > 1e-6;
}

CollisionResult ArePolygonsIntersecting(const Polygon& a, const Polygon& b, Vec2 disp_a, Vec2 disp_b) {
  CollisionResult res{true, true, {}};
  double min_distance = std::numeric_limits<double>::infinity();
  Vec2 axis{};
  const Vec2 rel{disp_a.x - disp_b.x, disp_a.y - disp_b.y};
  for (const Polygon* poly : {&a, &b}) {
    for (std::size_t i = 0; i + 1 < poly->size(); ++i) {
      const Vec2 p1 = (*poly)[i], p2 = (*poly)[i + 1];
      Vec2 normal{-p2.y + p1.y, p2.x - p1.x};
      const double norm = std::sqrt(normal.x * normal.x + normal.y * normal.y);
      normal = {normal.x / norm, normal.y / norm};
      double min_a = 0, max_a = 0, min_b = 0, max_b = 0;
      Project(a, normal, &min_a, &max_a);
      Project(b, normal, &min_b, &max_b);
      if (IntervalDistance(min_a, max_a, min_b, max_b) > 0) res.intersecting = false;
      const double vp = Dot(normal, rel);
      if (vp < 0) {
        min_a += vp;
      } else {
        max_a += vp;
      }
      const double distance = IntervalDistance(min_a, max_a, min_b, max_b);
      if (distance > 0) res.will_intersect = false;
      // Once both are false they stay false and no translation is returned: stop (highway-env only leaves the inner
      // loop, with the same result).
      if (!res.intersecting && !res.will_intersect) return res;
      if (std::abs(distance) < min_distance) {
        min_distance = std::abs(distance);
        const Vec2 ca = Centre(a), cb = Centre(b);
        const Vec2 d{ca.x - cb.x, ca.y - cb.y};
        axis = Dot(d, normal) > 0 ? normal : Vec2{-normal.x, -normal.y};
      }
    }
  }
  if (res.will_intersect) res.translation = {min_distance * axis.x, min_distance * axis.y};
  return res;
}

}  // namespace sratrl::sim
