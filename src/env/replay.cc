// The replay of a recorded window in HighwayEnv (env/replay.h): start, per-frame poses, the reactive switch and
// crash attribution.
#include "sratrl/env/replay.h"

#include <algorithm>
#include <cmath>

#include "sratrl/core/check.h"
#include "sratrl/env/highway_env.h"
#include "sratrl/ngsim/replay_scene.h"
#include "sratrl/sim/controller.h"
#include "sratrl/sim/idm.h"
#include "sratrl/sim/road.h"

namespace sratrl::env {
namespace {

constexpr std::uint8_t kReplayed = 0, kSwitched = 1;

// Where a car that is not on the road waits: far behind it, 20 m apart (out of every lane, sensor and pair test).
sim::ScriptedPose Parked(int i) { return {i, -1e5 - 20.0 * i, 0.0, 0.0, 0.0}; }

// Who ran into whom, for a recorded car j that cannot react: overlapping laterally (a rear-end), the car behind;
// side by side (a side-swipe), the car moving faster toward the other.
bool ReplayedCarAtFault(const sim::Traffic& t, int j) {
  const double dy = t.y[j] - t.y[0];
  if (std::abs(dy) < (t.width[0] + t.width[j]) / 2) return t.x[j] < t.x[0];
  const double toward = dy > 0 ? -1.0 : 1.0;  // the direction from j to the ego
  return toward * t.speed[j] * t.sin_h[j] > -toward * t.speed[0] * t.sin_h[0];
}

}  // namespace

bool UnsafeGap(const sim::IdmParams& idm, double gap, double speed, double leader_speed) {
  if (gap <= 0) return true;
  const double closing = speed - leader_speed;
  if (closing <= 0) return false;
  const double s0 = idm.distance_wanted - sim::BodyParams{}.length;
  const double desired = s0 + speed * idm.time_wanted + speed * closing / sim::IdmTwoSqrtAb(idm);
  if (closing * closing / (2 * gap) > 0.75) return true;
  if (gap < std::max(6.0, 0.45 * desired) && closing > 1) return true;
  return desired - gap > std::max(2.0, 0.1 * desired) && gap / closing < 3;
}

EnvConfig ReplayConfig(const EnvConfig& base, const ngsim::ReplayScene& scene, const ReplayOptions& options) {
  EnvConfig c = base;
  c.lanes = scene.lanes;
  c.lane_width = scene.lane_width;
  c.goal_lane = -1;
  if (!options.continue_after_end) {
    const double steps = std::max(1.0, std::floor(scene.duration * c.policy_frequency + 1e-9));
    c.duration = steps / c.policy_frequency;
  }
  return c;
}

HighwayEnv::HighwayEnv(const EnvConfig& base, std::shared_ptr<const ngsim::ReplayScene> scene,
                       const ReplayOptions& options)
    : HighwayEnv(ReplayConfig(base, *scene, options)) {
  if (!(options.idm_time_headway > 0)) throw InputError("replay: the IDM time headway must be positive");
  ngsim::RequirePlausible(*scene);
  params_.idm.time_wanted = options.idm_time_headway;
  world_ = sim::World(params_);
  scene_ = std::move(scene);
  replay_options_ = options;
}

std::vector<sim::VehicleInit> HighwayEnv::ReplayStart() const {
  const ngsim::ReplayScene& s = *scene_;
  std::vector<sim::VehicleInit> v(s.tracks.size() + 1);
  sim::VehicleInit& ego = v[0];
  ego.x = s.ego_x;
  ego.y = s.ego_y;
  ego.heading = s.ego_heading;
  ego.speed = s.ego_speed;
  ego.lane = ego.target_lane = sim::ClosestLane(params_.road, ego.x, ego.y, ego.heading);
  ego.target_speed = params_.ego.target_speeds[sim::SpeedToIndex(params_.ego, ego.speed)];
  ego.delta = params_.idm.delta;
  for (std::size_t k = 0; k < s.tracks.size(); ++k) {
    const ngsim::ReplayTrack& tr = s.tracks[k];
    const int i = static_cast<int>(k) + 1;
    sim::VehicleInit& car = v[k + 1];
    ngsim::RoadState st;
    const sim::ScriptedPose p =
        ngsim::StateAt(tr, 0.0, &st) ? sim::ScriptedPose{i, st.x, st.y, st.heading, st.speed} : Parked(i);
    car.x = p.x;
    car.y = p.y;
    car.heading = p.heading;
    car.speed = p.speed;
    car.lane = car.target_lane = sim::ClosestLane(params_.road, p.x, p.y, p.heading);
    car.target_speed = tr.max_speed;  // IDM's desired speed once switched
    car.delta = params_.idm.delta;
    car.check_collisions = false;  // recorded cars collide with the ego only
    car.length = tr.length;
    car.width = tr.width;
  }
  return v;
}

void HighwayEnv::ReplayPoses(double t) {
  poses_.clear();
  const auto& tracks = scene_->tracks;
  for (std::size_t k = 0; k < tracks.size(); ++k) {
    const auto i = k + 1;
    if (mode_[i] != kReplayed) continue;
    ngsim::RoadState st;
    if (ngsim::StateAt(tracks[k], t, &st)) {
      poses_.push_back({static_cast<int>(i), st.x, st.y, st.heading, st.speed});
    } else if (replay_options_.continue_after_end && t > tracks[k].states.back().t) {
      mode_[i] = kSwitched;  // drives on from its last recorded state
      ++replay_stats_.expired;
    } else {
      poses_.push_back(Parked(static_cast<int>(i)));
    }
  }
}

void HighwayEnv::AfterReplayFrame() {
  sim::Traffic& t = world_.mutable_traffic();
  for (const sim::ScriptedPose& p : poses_) {  // replayed cars never decide a lane change of their own
    t.target_lane[p.vehicle] = t.lane[p.vehicle];
    t.timer[p.vehicle] = 0;
  }
  if (replay_options_.reactive) {
    for (const sim::ScriptedPose& p : poses_) {
      const int i = p.vehicle;
      if (p.x < 0) continue;  // parked
      const int leader = world_.FindNeighbours(i, t.lane[i]).front;
      if (leader < 0 || (leader != 0 && mode_[leader] == kReplayed && !t.crashed[leader])) continue;
      const double gap = t.x[leader] - t.x[i] - (t.length[i] + t.length[leader]) / 2;
      if (UnsafeGap(params_.idm, gap, t.speed[i], t.speed[leader])) {
        mode_[i] = kSwitched;
        ++replay_stats_.switches;
      }
    }
  }
  if (t.crashed[0] && replay_stats_.crash == CrashCause::kNone) {
    replay_stats_.crash = CrashCause::kEgo;
    for (int j = 1; j < t.size(); ++j) {
      if (t.crashed[j] && mode_[j] == kReplayed && ReplayedCarAtFault(t, j)) replay_stats_.crash = CrashCause::kReplayed;
    }
  }
}

}  // namespace sratrl::env
