// Gymnasium-shaped environment over the simulator: reset(seed) -> (obs, info), step(a) -> (obs, reward, cost,
// terminated, truncated, info). One class serves every registered scenario; EnvConfig says which reward,
// traffic and geometry apply. Observation: M rows of (presence, x, y, vx, vy), highway-env Kinematics.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "sratrl/core/rng.h"
#include "sratrl/env/config.h"
#include "sratrl/env/replay.h"
#include "sratrl/sim/world.h"

namespace sratrl::env {

inline constexpr int kObsFeatures = 5;
inline constexpr int kNumActions = 5;  // LANE_LEFT, IDLE, LANE_RIGHT, FASTER, SLOWER

/// What a step or reset reports besides the observation.
struct StepInfo {
  double speed = 0;  // ego speed [m/s]
  bool crashed = false;
  bool offroad = false;
  bool on_goal_lane = false;  // lanechange: current lane == goal lane
  int lane = 0;               // ego's current (closest) lane
  int target_lane = 0;
  double cost = 0;  // THW cost of this step, in [0, 1] (cost_combine = sum: up to the neighbour count)
  // Reward terms: highway (collision, right_lane, high_speed, on_road) or lanechange (r_s, r_e, r_g, -).
  double term[4] = {0, 0, 0, 0};
};

struct StepResult {
  double reward = 0;
  double cost = 0;
  bool terminated = false;
  bool truncated = false;
  StepInfo info;
};

class HighwayEnv {
 public:
  explicit HighwayEnv(const EnvConfig& config, std::uint64_t seed = 0);
  /// The replay of a recorded window (env/replay.h) with `base`'s task on the scene's road.
  HighwayEnv(const EnvConfig& base, std::shared_ptr<const ngsim::ReplayScene> scene, const ReplayOptions& options);

  /// New episode; with a seed the generator is re-seeded (as gymnasium), without it the stream continues.
  StepInfo Reset(std::optional<std::uint64_t> seed, float* obs);
  /// New episode from given vehicles (index 0 = ego), e.g. a recorded highway-env state.
  StepInfo ResetFromVehicles(std::span<const sim::VehicleInit> vehicles, float* obs);
  /// One policy step (frames_per_step simulation frames); writes the next observation.
  StepResult Step(int action, float* obs);

  /// The complete episode state (traffic, generator, clock) as plain numbers, for checkpoints; SetState restores
  /// it so that the episode continues bit-identically. Not for a replay (InputError).
  [[nodiscard]] std::vector<double> GetState() const;
  void SetState(const std::vector<double>& state);

  /// Convenience forms returning the observation.
  std::vector<float> Reset(std::optional<std::uint64_t> seed = std::nullopt);
  std::vector<float> Step(int action, StepResult* result);

  void Observe(float* obs) const;
  [[nodiscard]] int obs_size() const { return config_.observation_vehicles * kObsFeatures; }
  [[nodiscard]] int obs_rows() const { return config_.observation_vehicles; }
  [[nodiscard]] int max_episode_steps() const;
  [[nodiscard]] double time() const { return time_; }
  [[nodiscard]] int policy_steps() const { return policy_steps_; }
  /// Declared per-step reward bounds of the configured reward.
  [[nodiscard]] std::pair<double, double> reward_range() const;
  [[nodiscard]] const sim::World& world() const { return world_; }
  [[nodiscard]] const EnvConfig& config() const { return config_; }
  /// Called after every simulation frame (for frame-level recording and checks); empty by default.
  void SetFrameObserver(std::function<void(int frame)> observer) { frame_observer_ = std::move(observer); }
  /// THW cost of the current state (eq. 8): over the ego's lane and target lane neighbours that cost_neighbours
  /// names, the worst (cost_combine = max) or the sum; 1 on a collision.
  [[nodiscard]] double CurrentCost() const;
  /// Whether every vehicle's state is finite.
  [[nodiscard]] bool StateFinite() const;
  /// The replayed window, or null.
  [[nodiscard]] const ngsim::ReplayScene* replay_scene() const { return scene_.get(); }
  [[nodiscard]] const ReplayStats& replay_stats() const { return replay_stats_; }
  /// Replay: whether vehicle i (>= 1) is still replayed (not switched to IDM/MOBIL).
  [[nodiscard]] bool replayed(int i) const { return scene_ && mode_[static_cast<std::size_t>(i)] == 0; }

 private:
  StepInfo MakeInfo(double* reward_out) const;
  [[nodiscard]] bool EgoOnRoad() const;
  std::vector<sim::VehicleInit> ReplayStart() const;
  void ReplayPoses(double t);  // poses_ of the replayed cars at time t (switching expired tracks in continue mode)
  void AfterReplayFrame();     // the reactive switch and crash attribution

  // The cost options, parsed once (a step compares no strings).
  struct CostRule {
    bool rear = true;     // cost_neighbours: front-rear
    bool centre = false;  // cost_gap: centre-to-centre
    bool sum = false;     // cost_combine: sum
  };

  EnvConfig config_;
  CostRule cost_rule_;
  RewardKind reward_kind_ = RewardKind::kHighway;    // config_.reward, parsed once
  TrafficKind traffic_kind_ = TrafficKind::kHighwayEnv;
  sim::SimParams params_;
  sim::World world_;
  Pcg64 rng_;
  double time_ = 0;
  int policy_steps_ = 0;
  int frames_ = 0;
  double prev_x_ = 0, prev_y_ = 0;
  double obs_y_range_ = 16;
  int total_frames_ = 0;
  std::function<void(int)> frame_observer_;
  // Replay (null scene: synthetic traffic).
  std::shared_ptr<const ngsim::ReplayScene> scene_;
  ReplayOptions replay_options_;
  std::vector<std::uint8_t> mode_;  // per vehicle: 0 replayed, 1 switched (IDM/MOBIL)
  std::vector<sim::ScriptedPose> poses_;
  ReplayStats replay_stats_;
};

/// SimParams that an EnvConfig implies.
[[nodiscard]] sim::SimParams MakeSimParams(const EnvConfig& c);

}  // namespace sratrl::env
