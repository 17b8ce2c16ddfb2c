#include "sratrl/sim/road.h"

#include <cmath>

#include "sratrl/sim/numeric.h"

namespace sratrl::sim {
namespace {

// distance_with_heading, evaluated exactly as highway-env does (the heading term is the same for every lane,
// but adding it can round two different lateral distances to a tie, so it is kept).
double DistanceWithHeading(const RoadParams& road, int lane, double x, double y, double heading_term) {
  const double r = LaneLateral(road, lane, y);
  const double d = std::abs(r) + std::max(x - road.length, 0.0) + std::max(-x, 0.0);
  return d + heading_term;
}

}  // namespace

int ClosestLaneSearch(const RoadParams& road, double x, double y, double heading) {
  // Only the two lanes around y can be the closest.
  const double f = std::floor(y / road.lane_width);
  if (!(f >= 0)) return 0;  // NaN too
  if (f >= road.lanes - 1) return road.lanes - 1;
  const int lo = static_cast<int>(f);
  // Adding the same heading and end-of-road terms cannot reorder two distances this far apart; only near a tie is
  // the full expression (whose rounding decides the tie) evaluated.
  const double gap = std::abs(LaneLateral(road, lo, y)) - std::abs(LaneLateral(road, lo + 1, y));
  if (std::abs(gap) > 1e-6) return gap > 0 ? lo + 1 : lo;
  const double heading_term = 1.0 * std::abs(WrapToPi(heading - 0.0));
  const double d_lo = DistanceWithHeading(road, lo, x, y, heading_term);
  const double d_hi = DistanceWithHeading(road, lo + 1, x, y, heading_term);
  return d_hi < d_lo ? lo + 1 : lo;
}

}  // namespace sratrl::sim
