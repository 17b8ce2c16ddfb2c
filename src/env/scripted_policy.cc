#include "sratrl/env/scripted_policy.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "sratrl/core/check.h"
#include "sratrl/core/rng.h"
#include "sratrl/env/reward.h"

namespace sratrl::env {
namespace {

constexpr int kIdle = 1, kLaneRight = 2, kFaster = 3, kSlower = 4;  // LANE_LEFT is 0

class Idle final : public ScriptedPolicy {
 public:
  int Act(const HighwayEnv&) override { return kIdle; }
};

class Random final : public ScriptedPolicy {
 public:
  void BeginEpisode(std::uint64_t seed) override { rng_ = Pcg64(DeriveSeed(seed, 0x9011c7)); }
  int Act(const HighwayEnv&) override { return static_cast<int>(rng_.Integers(kNumActions)); }

 private:
  Pcg64 rng_{0};
};

// Heads for the goal lane, then slows down to the lowest target speed (a naive "safe" driver).
class KeepRight final : public ScriptedPolicy {
 public:
  int Act(const HighwayEnv& e) override {
    return e.world().traffic().target_lane[0] < e.config().goal_lane_index() ? kLaneRight : kSlower;
  }
};

class Expert final : public ScriptedPolicy {
 public:
  explicit Expert(const ExpertConfig& c) : c_(c) {}

  int Act(const HighwayEnv& env) override {
    obs_.resize(static_cast<std::size_t>(env.obs_size()));
    // Best score over the second action for each first action: the second is chosen again at the next decision.
    std::array<double, kNumActions> best{};
    best.fill(-std::numeric_limits<double>::infinity());
    for (int a0 = 0; a0 < kNumActions; ++a0) {
      HighwayEnv first = env;
      first.SetFrameObserver({});
      double score0 = 0;
      if (!Advance(first, a0, 1.0, &score0)) {
        best[a0] = score0;
        continue;
      }
      for (int a1 = 0; a1 < kNumActions; ++a1) {
        HighwayEnv sim = first;
        double score = score0, weight = c_.discount;
        bool alive = Advance(sim, a1, weight, &score);
        for (int k = 2; alive && k < c_.horizon; ++k) {
          weight *= c_.discount;
          alive = Advance(sim, FollowerAction(sim, c_.headway, c_.follower_to_goal), weight, &score);
        }
        // Past the horizon the last step's reward is assumed to persist until the episode ends (lane and speed
        // held): what makes reaching the goal lane early worth more than a few steps of the horizon.
        if (alive) {
          const int left = sim.max_episode_steps() - sim.policy_steps();
          score += weight * last_reward_ * c_.discount * (1 - std::pow(c_.discount, left)) / (1 - c_.discount);
        }
        best[a0] = std::max(best[a0], score);
      }
    }
    // Ties (e.g. a lane change that does nothing on the edge lane) go to the earlier of IDLE, then index order.
    int choice = kIdle;
    for (int a = 0; a < kNumActions; ++a) {
      if (best[a] > best[choice] + 1e-9) choice = a;
    }
    return choice;
  }

 private:
  // One decision on the copy; adds its weighted score. False once the episode is over (crash, off-road, time).
  bool Advance(HighwayEnv& sim, int action, double weight, double* score) const {
    const StepResult r = sim.Step(action, obs_.data());
    // The goal term on top of the task's reward: the expert's job is to reach the goal lane, not only to score.
    const double goal_term = GoalTerm(r.info.lane, sim.config().goal_lane_index(), sim.config().lanes);
    last_reward_ = r.reward + c_.goal_weight * goal_term;
    *score += weight * (last_reward_ - c_.cost_weight * r.cost);
    if (r.info.crashed || r.info.offroad) *score -= weight * c_.crash_penalty;
    return !r.terminated && !r.truncated;
  }

  ExpertConfig c_;
  mutable std::vector<float> obs_;
  mutable double last_reward_ = 0;
};

}  // namespace

int FollowerAction(const HighwayEnv& env, double headway, bool toward_goal) {
  const auto& t = env.world().traffic();
  const double v = t.speed[0];
  const double length = sim::BodyParams{}.length;
  // Keeping `headway` to a leader at gap `gap` (bumper to bumper) closing at `closing`, plus the braking distance
  // needed to shed the closing speed at 3 m/s^2.
  auto needed = [&](double closing) { return headway * v + (closing > 0 ? closing * closing / 6.0 : 0.0); };
  const int lane = t.target_lane[0];
  if (toward_goal && lane == t.lane[0] && lane < env.config().goal_lane_index()) {
    // One lane toward the goal when the new leader is at least `headway` away and the new follower at least 1 s.
    const sim::Neighbours nb = env.world().FindNeighbours(0, lane + 1);
    const bool front_ok = nb.front < 0 || t.x[nb.front] - t.x[0] - length >= needed(v - t.speed[nb.front]);
    const bool rear_ok = nb.rear < 0 || t.x[0] - t.x[nb.rear] - length >= t.speed[nb.rear] +
                                            std::pow(std::max(0.0, t.speed[nb.rear] - v), 2) / 6.0;
    if (front_ok && rear_ok) return kLaneRight;
  }
  const sim::Neighbours nb = env.world().FindNeighbours(0, lane);
  if (nb.front < 0) return kFaster;
  const double gap = t.x[nb.front] - t.x[0] - length;
  const double closing = v - t.speed[nb.front];
  if (gap < needed(closing)) return kSlower;
  if (gap > needed(closing) + 2.0 * v && closing < 0) return kFaster;
  return kIdle;
}

ExpertConfig CautiousExpert() {
  ExpertConfig c;
  c.cost_weight = 64;
  c.follower_to_goal = true;
  return c;
}

const std::vector<std::string>& ScriptedPolicyNames() {
  static const std::vector<std::string> names = {"idle", "random", "keep-right", "expert", "expert-cautious"};
  return names;
}

std::unique_ptr<ScriptedPolicy> MakeScriptedPolicy(const std::string& name, const ExpertConfig& expert) {
  if (name == "idle") return std::make_unique<Idle>();
  if (name == "random") return std::make_unique<Random>();
  if (name == "keep-right") return std::make_unique<KeepRight>();
  if (name == "expert") return std::make_unique<Expert>(expert);
  if (name == "expert-cautious") return std::make_unique<Expert>(CautiousExpert());
  throw InputError(fmt::format("unknown policy '{}' (known: {})", name, fmt::join(ScriptedPolicyNames(), ", ")));
}

}  // namespace sratrl::env
