#include "sratrl/ngsim/car_following.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "sratrl/core/check.h"
#include "sratrl/sim/idm.h"

namespace sratrl::ngsim {

FollowingTrace FollowRecordedLeader(const RawTrack& leader, const RawTrack& follower, const sim::IdmParams& idm) {
  std::map<std::int64_t, const RawState*> lead;
  for (const RawState& s : leader.states) lead[s.time_ms] = &s;
  std::vector<std::pair<const RawState*, const RawState*>> frames;  // (leader, follower) at common times
  for (const RawState& s : follower.states) {
    if (const auto it = lead.find(s.time_ms); it != lead.end()) frames.emplace_back(it->second, &s);
  }
  if (frames.size() < 2) throw InputError("the leader and the follower share fewer than two frames");
  const double half = (leader.length + follower.length) / 2;  // centre distance - bumper gap
  double v0 = 0;
  for (const RawState& s : follower.states) v0 = std::max(v0, s.speed);
  FollowingTrace out;
  double x = frames[0].second->x, v = frames[0].second->speed;
  double se_gap = 0, se_speed = 0;
  out.min_simulated_gap = out.min_recorded_gap = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const RawState& l = *frames[k].first;
    const RawState& f = *frames[k].second;
    FollowingSample s;
    s.time = static_cast<double>(l.time_ms - frames[0].first->time_ms) / 1000.0;
    s.recorded_gap = l.x - f.x - half;
    s.simulated_gap = l.x - x - half;
    s.recorded_speed = f.speed;
    s.simulated_speed = v;
    out.samples.push_back(s);
    se_gap += (s.simulated_gap - s.recorded_gap) * (s.simulated_gap - s.recorded_gap);
    se_speed += (s.simulated_speed - s.recorded_speed) * (s.simulated_speed - s.recorded_speed);
    out.min_simulated_gap = std::min(out.min_simulated_gap, s.simulated_gap);
    out.min_recorded_gap = std::min(out.min_recorded_gap, s.recorded_gap);
    if (s.simulated_gap <= 0) {
      out.collided = true;
      break;
    }
    if (k + 1 == frames.size()) break;
    const double dt = static_cast<double>(frames[k + 1].first->time_ms - l.time_ms) / 1000.0;
    // highway-env's IDM: centre-to-centre gap, closing speed v - v_leader, command clipped to acc_max.
    const double centre_gap = l.x - x;
    const double acc = std::clamp(
        sim::IdmAcceleration(idm, idm.delta, v, v0, true, centre_gap, sim::IdmDesiredGap(idm, v, v - l.speed)),
        -idm.acc_max, idm.acc_max);
    x += v * dt;
    v = std::max(0.0, v + acc * dt);
  }
  const auto n = static_cast<double>(out.samples.size());
  out.gap_rmse = std::sqrt(se_gap / n);
  out.speed_rmse = std::sqrt(se_speed / n);
  return out;
}

}  // namespace sratrl::ngsim
