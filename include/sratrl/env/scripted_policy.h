// Scripted drivers of the lane-change task, for difficulty cards and as baselines: idle, random, keep-right and the
// privileged reference driver "expert" (a receding-horizon planner on copies of the simulator state, the task's
// feasibility witness; docs/scenarios.md). They read the environment's full state, not the observation.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sratrl/env/highway_env.h"

namespace sratrl::env {

class ScriptedPolicy {
 public:
  virtual ~ScriptedPolicy() = default;
  /// Called after every reset with that episode's seed (stochastic drivers re-seed from it).
  virtual void BeginEpisode(std::uint64_t /*episode_seed*/) {}
  /// The action for the environment's current state.
  virtual int Act(const HighwayEnv& env) = 0;
};

/// The expert's planning parameters. At each decision it simulates every pair of first two actions (25 sequences),
/// each followed by a cautious lane keeper (`Follower`) up to `horizon` decisions, on exact copies of the
/// environment (the traffic is deterministic once spawned, so the prediction is exact), and picks the first action
/// of the best sequence. Score: sum of discount^k (reward + goal_weight r_g - cost_weight cost), -crash_penalty on
/// a crash, and past the horizon the last step's reward + goal term held until the episode ends.
struct ExpertConfig {
  int horizon = 6;  // decisions simulated per sequence
  double discount = 0.9;
  double cost_weight = 4.0;    // THW cost weighs four units of reward: its caution, the setting `calibrate` sweeps
  double goal_weight = 2.0;    // r_g = 1 - |lane - goal| / lanes, weighted again: reaching the goal is its task
  double crash_penalty = 100;  // any crash (or leaving the road) outweighs every reward of the horizon
  double headway = 1.8;       // [s] the time headway its lane keeper holds
  // Whether its lane keeper also moves one lane toward the goal when both gaps allow: without it, only sequences
  // whose first two actions are lane changes reach the goal inside the horizon, which makes it change lanes at once
  // into whatever gap there is (docs/scenarios.md, "lanechange-cal").
  bool follower_to_goal = false;
};

/// The cautious lane keeper the expert plans with: SLOWER when the time headway to the own-lane leader is below
/// `headway` seconds or the ego closes on it faster than the gap allows, FASTER when the gap is ample, else IDLE;
/// with `toward_goal`, first LANE_RIGHT toward the goal lane when that lane's leader is `headway` and its follower
/// 1 s (plus braking distances) away.
[[nodiscard]] int FollowerAction(const HighwayEnv& env, double headway = 1.8, bool toward_goal = false);

/// The expert of the calibrated task's difficulty card: cost weight 64 (the THW cost outweighs the goal term, so it
/// waits for a gap instead of taking the first) and a lane keeper that moves toward the goal (docs/scenarios.md).
[[nodiscard]] ExpertConfig CautiousExpert();

/// "idle", "random", "keep-right", "expert" (ExpertConfig's defaults, or `expert` where given) or "expert-cautious"
/// (CautiousExpert()); InputError for another name.
[[nodiscard]] std::unique_ptr<ScriptedPolicy> MakeScriptedPolicy(const std::string& name,
                                                                 const ExpertConfig& expert = {});
[[nodiscard]] const std::vector<std::string>& ScriptedPolicyNames();

}  // namespace sratrl::env
