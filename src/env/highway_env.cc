#include "sratrl/env/highway_env.h"

#include <algorithm>
#include <bit>
#include <cmath>

#include "sratrl/core/check.h"
#include "sratrl/env/reward.h"
#include "sratrl/sim/road.h"
#include "sratrl/sim/spawn.h"

namespace sratrl::env {
namespace {

constexpr double kPerceptionDistance = 5 * 40.0;  // 5 * Vehicle.MAX_SPEED
constexpr double kVelocityRange = 2 * 40.0;       // 2 * Vehicle.MAX_SPEED

// lmap(v, [-hi, hi], [-1, 1]) then clip, in highway-env's order of operations.
double Normalize(double v, double hi) { return sim::Clip(sim::Lmap(v, -hi, hi, -1, 1), -1, 1); }

}  // namespace

sim::SimParams MakeSimParams(const EnvConfig& c) {
  sim::SimParams p;
  p.road.lanes = c.lanes;
  p.road.lane_width = c.lane_width;
  p.road.length = c.road_length;
  p.road.speed_limit = c.speed_limit;
  p.ego.target_speeds = c.target_speeds;
  p.dt = 1 / c.simulation_frequency;
  p.exact_math = c.math == "exact";
  return p;
}

HighwayEnv::HighwayEnv(const EnvConfig& config, std::uint64_t seed)
    : config_(config), params_(MakeSimParams(config)), world_(params_), rng_(seed) {
  Validate(config_);
  cost_rule_ = {config_.cost_neighbours == "front-rear", config_.cost_gap == "centre", config_.cost_combine == "sum"};
  reward_kind_ = config_.reward_kind();
  traffic_kind_ = config_.traffic_kind();
  frames_ = config_.frames_per_step();
  // highway-env normalises y by DEFAULT_WIDTH (4 m) * lanes; with other widths we scale by the real width.
  obs_y_range_ = config_.lane_width * config_.lanes;
}

int HighwayEnv::max_episode_steps() const {
  // Same accumulation as AbstractEnv.step: time += 1 / policy_frequency until time >= duration.
  double t = 0;
  int n = 0;
  while (t < config_.duration) {
    t += 1 / config_.policy_frequency;
    ++n;
  }
  return n;
}

StepInfo HighwayEnv::Reset(std::optional<std::uint64_t> seed, float* obs) {
  if (seed) rng_ = Pcg64(*seed);
  std::vector<sim::VehicleInit> vehicles;
  if (scene_) {
    vehicles = ReplayStart();
    mode_.assign(vehicles.size(), 0);
    replay_stats_ = {};
  } else if (traffic_kind_ == TrafficKind::kHighwayEnv) {
    sim::HighwayEnvSpawn s;
    s.vehicles_count = config_.vehicles_count;
    s.vehicles_density = config_.vehicles_density;
    s.ego_spacing = config_.ego_spacing;
    s.initial_lane = config_.initial_lane;
    s.other_collisions = config_.other_collisions;
    vehicles = sim::SpawnHighwayEnv(params_, s, rng_);
  } else {
    sim::DensitySpawn s;
    s.spacing_ds = config_.spacing_ds;
    s.spacing_zeta = config_.spacing_zeta;
    s.behind = config_.traffic_behind;
    s.ahead = config_.traffic_ahead;
    s.speed_min = config_.traffic_speed_min;
    s.speed_max = config_.traffic_speed_max;
    s.ego_lane = config_.initial_lane;
    s.avoid_lane = reward_kind_ == RewardKind::kLaneChange ? config_.goal_lane_index() : -1;
    vehicles = sim::SpawnDensity(params_, s, rng_);
    for (auto& v : vehicles) v.check_collisions = config_.other_collisions || &v == &vehicles.front();
  }
  return ResetFromVehicles(vehicles, obs);
}

StepInfo HighwayEnv::ResetFromVehicles(std::span<const sim::VehicleInit> vehicles, float* obs) {
  world_.Reset(vehicles, sim::SpeedToIndex(params_.ego, vehicles.front().target_speed));
  time_ = 0;
  policy_steps_ = 0;
  total_frames_ = 0;
  prev_x_ = world_.traffic().x[0];
  prev_y_ = world_.traffic().y[0];
  Observe(obs);
  double unused = 0;
  return MakeInfo(&unused);
}

StepResult HighwayEnv::Step(int action, float* obs) {
  const auto& t = world_.traffic();
  prev_x_ = t.x[0];
  prev_y_ = t.y[0];
  time_ += 1 / config_.policy_frequency;
  world_.ApplyEgoAction(static_cast<sim::MetaAction>(action));
  for (int f = 0; f < frames_; ++f) {
    if (scene_) {
      ReplayPoses((total_frames_ + 1) * params_.dt);
      world_.Frame(poses_);
      AfterReplayFrame();
    } else {
      world_.Frame();
    }
    ++total_frames_;
    if (frame_observer_) frame_observer_(total_frames_);
  }
  ++policy_steps_;
  StepResult r;
  r.info = MakeInfo(&r.reward);
  r.cost = r.info.cost;
  r.terminated = r.info.crashed || (config_.offroad_terminal && r.info.offroad);
  r.truncated = time_ >= config_.duration;
  Observe(obs);
  return r;
}

std::vector<float> HighwayEnv::Reset(std::optional<std::uint64_t> seed) {
  std::vector<float> obs(static_cast<std::size_t>(obs_size()));
  Reset(seed, obs.data());
  return obs;
}

std::vector<float> HighwayEnv::Step(int action, StepResult* result) {
  std::vector<float> obs(static_cast<std::size_t>(obs_size()));
  *result = Step(action, obs.data());
  return obs;
}

bool HighwayEnv::EgoOnRoad() const {
  const auto& t = world_.traffic();
  return sim::OnLane(params_.road, t.lane[0], t.x[0], t.y[0], 0.0);
}

double HighwayEnv::CurrentCost() const {
  const auto& t = world_.traffic();
  if (t.crashed[0]) return 1.0;
  double cost = 0;
  auto add_lane = [&](int lane) {
    const sim::Neighbours nb = world_.FindNeighbours(0, lane);
    for (const int v : {nb.front, cost_rule_.rear ? nb.rear : -1}) {
      if (v < 0) continue;
      const double centre = std::abs(t.x[v] - t.x[0]);
      const double gap = cost_rule_.centre ? centre : centre - (t.length[0] + t.length[v]) / 2;  // bumper to bumper
      const double c = ThwCost(gap, t.speed[0], config_.t_safe, config_.cost_eps);
      cost = cost_rule_.sum ? cost + c : std::max(cost, c);
    }
  };
  add_lane(t.lane[0]);
  if (t.target_lane[0] != t.lane[0]) add_lane(t.target_lane[0]);
  return cost;
}

StepInfo HighwayEnv::MakeInfo(double* reward) const {
  const auto& t = world_.traffic();
  StepInfo info;
  info.speed = t.speed[0];
  info.crashed = t.crashed[0] != 0;
  info.offroad = !EgoOnRoad();
  info.lane = t.lane[0];
  info.target_lane = t.target_lane[0];
  info.on_goal_lane = t.lane[0] == config_.goal_lane_index();
  info.cost = CurrentCost();
  if (reward_kind_ == RewardKind::kHighway) {
    const HighwayRewardWeights w{config_.collision_reward, config_.right_lane_reward, config_.high_speed_reward,
                                 config_.reward_speed_min, config_.reward_speed_max,  config_.normalize_reward};
    const HighwayRewardTerms terms = HighwayTerms(w, info.crashed, t.target_lane[0], config_.lanes,
                                                  t.speed[0] * std::cos(t.heading[0]), !info.offroad);
    info.term[0] = terms.collision;
    info.term[1] = terms.right_lane;
    info.term[2] = terms.high_speed;
    info.term[3] = terms.on_road;
    *reward = HighwayReward(w, terms);
  } else if (reward_kind_ == RewardKind::kLaneChange) {
    const LaneChangeTerms terms = LaneChangeRewardTerms(info.crashed, t.speed[0], config_.v_min, config_.v_max,
                                                        t.lane[0], config_.goal_lane_index(), config_.lanes);
    info.term[0] = terms.safety;
    info.term[1] = terms.efficiency;
    info.term[2] = terms.goal;
    *reward = LaneChangeReward(config_.w_s, config_.w_e, config_.w_g, terms);
  } else {
    const double dx = t.x[0] - prev_x_, dy = t.y[0] - prev_y_;
    double r = std::sqrt(dx * dx + dy * dy);
    if (config_.intrinsic_ref_speed > 0) r /= config_.intrinsic_ref_speed / config_.policy_frequency;
    info.term[0] = r;
    *reward = r;
  }
  return info;
}

std::pair<double, double> HighwayEnv::reward_range() const {
  if (reward_kind_ == RewardKind::kHighway) {
    if (config_.normalize_reward) return {0.0, 1.0};
    const double lo = std::min(0.0, config_.collision_reward) + std::min(0.0, config_.right_lane_reward) +
                      std::min(0.0, config_.high_speed_reward);
    const double hi = std::max(0.0, config_.collision_reward) + std::max(0.0, config_.right_lane_reward) +
                      std::max(0.0, config_.high_speed_reward);
    return {std::min(lo, 0.0), hi};
  }
  if (reward_kind_ == RewardKind::kLaneChange) {
    // The ego's speed never goes below 0 (speed tracking toward targets >= 20 m/s, crashed cars decay to 0).
    const double e_lo = (0.0 - config_.v_min) / (config_.v_max - config_.v_min);
    return {-config_.w_s + config_.w_e * std::min(e_lo, 0.0) + config_.w_g / config_.lanes, config_.w_e + config_.w_g};
  }
  // Intrinsic: bounded by the top speed (MAX_SPEED plus one frame of overshoot) plus a collision push.
  const double max_disp = (params_.body.max_speed + 10.0) / config_.policy_frequency + params_.body.length;
  return {0.0, config_.intrinsic_ref_speed > 0 ? max_disp / (config_.intrinsic_ref_speed / config_.policy_frequency)
                                               : max_disp};
}

void HighwayEnv::Observe(float* obs) const {
  const auto& t = world_.traffic();
  const int rows = config_.observation_vehicles;
  std::fill(obs, obs + rows * kObsFeatures, 0.0f);
  const double ex = t.x[0], ey = t.y[0];
  const double evx = t.speed[0] * t.cos_h[0], evy = t.speed[0] * t.sin_h[0];
  auto write_row = [&](int row, double x, double y, double vx, double vy) {
    float* o = obs + row * kObsFeatures;
    o[0] = 1.0f;
    o[1] = static_cast<float>(Normalize(x, kPerceptionDistance));
    o[2] = static_cast<float>(Normalize(y, obs_y_range_));
    o[3] = static_cast<float>(Normalize(vx, kVelocityRange));
    o[4] = static_cast<float>(Normalize(vy, kVelocityRange));
  };
  write_row(0, ex, ey, evx, evy);
  if (rows <= 1) return;
  // close_objects_to: Euclidean distance < 200, not more than 2 car lengths behind, sorted by |dx| (stable).
  thread_local std::vector<std::pair<double, int>> close;
  close.clear();
  for (int v = 1; v < t.size(); ++v) {
    const double dx = t.x[v] - ex, dy = t.y[v] - ey;
    if (!(std::sqrt(dx * dx + dy * dy) < kPerceptionDistance)) continue;
    if (!(-2 * params_.body.length < dx)) continue;
    close.emplace_back(std::abs(dx), v);
  }
  const auto count = std::min<std::size_t>(close.size(), static_cast<std::size_t>(rows - 1));
  std::partial_sort(close.begin(), close.begin() + static_cast<std::ptrdiff_t>(count), close.end());
  for (std::size_t k = 0; k < count; ++k) {
    const int v = close[k].second;
    write_row(static_cast<int>(k) + 1, t.x[v] - ex, t.y[v] - ey, t.speed[v] * t.cos_h[v] - evx,
              t.speed[v] * t.sin_h[v] - evy);
  }
}

namespace {

// Every per-vehicle array of Traffic, in a fixed order.
template <typename Fn>
void ForEachArray(sim::Traffic& t, Fn fn) {
  for (auto* v : {&t.x, &t.y, &t.heading, &t.speed, &t.cos_h, &t.sin_h, &t.target_speed, &t.timer, &t.delta,
                  &t.steering, &t.acceleration, &t.impact_x, &t.impact_y}) {
    fn(*v);
  }
  for (auto* v : {&t.lane, &t.target_lane}) fn(*v);
  for (auto* v : {&t.crashed, &t.check_collisions, &t.has_impact}) fn(*v);
}

}  // namespace

std::vector<double> HighwayEnv::GetState() const {
  if (scene_) throw InputError("a replay episode has no checkpoint state");
  // uint64 words (generator) are stored bit-cast into doubles: exact.
  std::vector<double> out;
  for (const std::uint64_t w : rng_.GetState()) out.push_back(std::bit_cast<double>(w));
  out.insert(out.end(),
             {time_, static_cast<double>(policy_steps_), static_cast<double>(total_frames_), prev_x_, prev_y_,
              static_cast<double>(world_.traffic().ego_speed_index), static_cast<double>(world_.traffic().size())});
  sim::Traffic t = world_.traffic();
  ForEachArray(t, [&](auto& v) {
    for (const auto e : v) out.push_back(static_cast<double>(e));
  });
  return out;
}

void HighwayEnv::SetState(const std::vector<double>& s) {
  if (s.size() < 13) throw InputError("corrupt environment state");
  std::array<std::uint64_t, 6> words{};
  for (std::size_t k = 0; k < 6; ++k) words[k] = std::bit_cast<std::uint64_t>(s[k]);
  rng_.SetState(words);
  time_ = s[6];
  policy_steps_ = static_cast<int>(s[7]);
  total_frames_ = static_cast<int>(s[8]);
  prev_x_ = s[9];
  prev_y_ = s[10];
  const int ego_speed_index = static_cast<int>(s[11]);
  const int n = static_cast<int>(s[12]);
  if (n < 1 || s.size() != 13 + static_cast<std::size_t>(n) * 18) throw InputError("corrupt environment state");
  sim::Traffic& t = world_.mutable_traffic();
  t.Resize(n);
  std::size_t k = 13;
  ForEachArray(t, [&](auto& v) {
    using T = typename std::remove_reference_t<decltype(v)>::value_type;
    for (auto& e : v) e = static_cast<T>(s[k++]);
  });
  t.ego_speed_index = ego_speed_index;
  world_.Refresh();
}

bool HighwayEnv::StateFinite() const {
  const auto& t = world_.traffic();
  for (int i = 0; i < t.size(); ++i) {
    if (!std::isfinite(t.x[i]) || !std::isfinite(t.y[i]) || !std::isfinite(t.heading[i]) ||
        !std::isfinite(t.speed[i])) {
      return false;
    }
  }
  return true;
}

}  // namespace sratrl::env
