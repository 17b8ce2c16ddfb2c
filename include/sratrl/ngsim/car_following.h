// The car-following check of docs/ngsim.md §7 on the recorded leader/follower pair: the leader is replayed, the
// follower starts from its first recorded state and is driven by the simulator's IDM (highway-env's parameters),
// on one lane; the trace compares its bumper gap and speed with the recording. The replay's reactive fallback
// (a replayed car that switches to IDM) drives with the same model.
#pragma once

#include <vector>

#include "sratrl/ngsim/raw.h"
#include "sratrl/sim/params.h"

namespace sratrl::ngsim {

struct FollowingSample {
  double time = 0;                         // s since the first common frame
  double recorded_gap = 0, simulated_gap = 0;      // bumper to bumper, m
  double recorded_speed = 0, simulated_speed = 0;  // follower, m/s
};

struct FollowingTrace {
  std::vector<FollowingSample> samples;
  double gap_rmse = 0, speed_rmse = 0, min_simulated_gap = 0, min_recorded_gap = 0;
  bool collided = false;  // the simulated bumper gap reached 0
};

/// Replays `leader` and drives the follower with IDM from its first state at the leader's frames (0.1 s), with
/// highway-env's step (position with the current speed, then the speed, kept >= 0). v0: the follower's highest
/// recorded speed (congested US-101 traffic has no posted-speed cruising). Needs common frames; InputError if none.
[[nodiscard]] FollowingTrace FollowRecordedLeader(const RawTrack& leader, const RawTrack& follower,
                                                  const sim::IdmParams& idm = {});

}  // namespace sratrl::ngsim
