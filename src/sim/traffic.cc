#include "sratrl/sim/traffic.h"

namespace sratrl::sim {

void Traffic::Resize(int n) {
  const auto m = static_cast<std::size_t>(n);
  for (auto* v : {&x, &y, &heading, &speed, &cos_h, &sin_h, &target_speed, &timer, &delta, &steering, &acceleration,
                  &impact_x, &impact_y, &length, &width}) {
    v->assign(m, 0.0);
  }
  lane.assign(m, 0);
  target_lane.assign(m, 0);
  crashed.assign(m, 0);
  check_collisions.assign(m, 1);
  has_impact.assign(m, 0);
}

}  // namespace sratrl::sim
