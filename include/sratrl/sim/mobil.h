// MOBIL lane-change decision as a pure function of the six IDM accelerations (spec §5.6).
#pragma once

#include "sratrl/sim/params.h"

namespace sratrl::sim {

/// The accelerations MOBIL compares; "pred" values assume the change has been made.
struct MobilInputs {
  double new_follower = 0;       // new follower now (0 without a follower)
  double new_follower_pred = 0;  // new follower behind the changing vehicle
  double self_now = 0;           // changing vehicle behind its current leader
  double self_pred = 0;          // changing vehicle behind its new leader
  double old_follower = 0;       // old follower behind the changing vehicle
  double old_follower_pred = 0;  // old follower behind the old leader
};

/// True when MOBIL accepts: safe for the new follower and an incentive above the threshold.
[[nodiscard]] inline bool MobilAccepts(const MobilParams& p, const MobilInputs& a) {
  if (a.new_follower_pred < -p.max_braking_imposed) return false;
  const double jerk = a.self_pred - a.self_now +
                      p.politeness * (a.new_follower_pred - a.new_follower + a.old_follower_pred - a.old_follower);
  return !(jerk < p.min_acc_gain);
}

}  // namespace sratrl::sim
