// `sratrl rollout`: scripted policies on a scenario, per-episode metrics, optional JSON recording.
#include <fmt/format.h>

#include <numeric>

#include "commands.h"
#include "sratrl/core/atomic_file.h"
#include "sratrl/core/check.h"
#include "sratrl/core/rng.h"
#include "sratrl/env/episode_json.h"
#include "sratrl/env/family/family_env.h"
#include "sratrl/env/highway_env.h"
#include "sratrl/env/scripted_policy.h"
#include "sratrl/rl/guidance.h"

namespace sratrl::cli {
namespace {

struct RolloutOptions {
  EnvOptions env;
  std::string policy = "idle";
  int episodes = 5;
  std::uint64_t seed = 0;
  std::string json_out;
  int record_episode = 0;
  int record = 0;
  std::string record_dir = "episodes";
  bool latch_curve = false;
  CLI::Option* record_dir_option = nullptr;  // to tell a given --record-dir from its default
};

// merge-v0, roundabout-v0, intersection-v0 (the network simulator, highway-env's default config): the drivers
// without a model of the road, idle (always IDLE) and random (uniform, seeded by the episode's seed).
int RunFamily(const RolloutOptions& o, env::family::FamilyId id) {
  const char* name = env::family::FamilyEnvName(id);
  if (o.policy != "idle" && o.policy != "random") {
    throw InputError(fmt::format("--policy {}: {} has the idle and random drivers (keep-right and expert plan on the "
                                 "straight-road scenarios)", o.policy, name));
  }
  if (!o.json_out.empty() || o.record > 0 || o.latch_curve || !o.env.config_file.empty() || !o.env.density.empty() ||
      !o.env.overrides.empty()) {
    throw InputError(fmt::format("rollout --scenario {}: no --json-out, --record, --latch-curve, --config, --density "
                                 "or --set yet (it runs highway-env's default config)", name));
  }
  env::family::FamilyEnv e(id);
  fmt::print("# scenario={} policy={} episodes={} seed={}\n", name, o.policy, o.episodes, o.seed);
  fmt::print("{:>7} {:>6} {:>5} {:>9} {:>5} {:>9} {:>9}\n", "episode", "seed", "steps", "return", "crash", "mean_v",
             "truncated");
  double sum_return = 0, sum_speed = 0;
  int crashes = 0;
  for (int ep = 0; ep < o.episodes; ++ep) {
    const std::uint64_t seed = o.seed + static_cast<std::uint64_t>(ep);
    Pcg64 actions(DeriveSeed(seed, 7));
    e.Reset(seed);
    double ret = 0, speed = 0;
    int steps = 0;
    env::family::FamilyStep r;
    do {
      r = e.Step(o.policy == "idle" ? 1 : static_cast<int>(actions.Integers(e.NumActions())));  // IDLE is 1 in each
      ret += r.reward;
      speed += r.speed;
      ++steps;
    } while (!r.terminated && !r.truncated);
    fmt::print("{:>7} {:>6} {:>5} {:>9.4f} {:>5} {:>9.3f} {:>9}\n", ep, seed, steps, ret, r.crashed ? 1 : 0,
               speed / steps, r.truncated ? 1 : 0);
    sum_return += ret;
    sum_speed += speed / steps;
    crashes += r.crashed ? 1 : 0;
  }
  const double n = o.episodes;
  fmt::print("# mean return={:.4f} crash_ratio={:.3f} mean_speed={:.3f}\n", sum_return / n, crashes / n,
             sum_speed / n);
  return 0;
}

int Run(const RolloutOptions& o) {
  if (o.record_dir_option != nullptr && o.record_dir_option->count() > 0 && o.record == 0) {
    throw InputError("--record-dir names the folder of --record N: give both");
  }
  if (const auto id = env::family::FamilyIdNamed(o.env.scenario)) return RunFamily(o, *id);
  const env::EnvConfig config = o.env.Resolve();
  env::HighwayEnv e(config);
  const std::unique_ptr<env::ScriptedPolicy> policy = env::MakeScriptedPolicy(o.policy);
  std::vector<float> obs(static_cast<std::size_t>(e.obs_size()));
  fmt::print("# scenario={} density={} policy={} episodes={} seed={}\n", config.scenario, config.density, o.policy,
             o.episodes, o.seed);
  fmt::print("{:>7} {:>6} {:>5} {:>9} {:>8} {:>5} {:>7} {:>9} {:>9}\n", "episode", "seed", "steps", "return", "cost",
             "crash", "offroad", "mean_v", "goal_lane");
  double sum_return = 0, sum_cost = 0, sum_speed = 0;
  int crashes = 0, goals = 0;
  std::vector<std::vector<double>> episode_costs;
  if (!o.json_out.empty() && (o.record_episode < 0 || o.record_episode >= o.episodes)) {
    throw InputError(fmt::format("--record-episode {} is not one of the {} episodes (0 to {})", o.record_episode,
                                 o.episodes, o.episodes - 1));
  }
  for (int ep = 0; ep < o.episodes; ++ep) {
    const std::uint64_t seed = o.seed + static_cast<std::uint64_t>(ep);
    e.Reset(seed, obs.data());
    policy->BeginEpisode(seed);
    std::unique_ptr<env::EpisodeRecorder> rec;
    const bool to_json_out = !o.json_out.empty() && ep == o.record_episode;
    if (to_json_out || ep < o.record) {
      rec = std::make_unique<env::EpisodeRecorder>(e);
      rec->Record(e, -1, nullptr);
    }
    double ret = 0, cost = 0, speed = 0;
    int steps = 0;
    env::StepResult r;
    episode_costs.emplace_back();
    do {
      const int a = policy->Act(e);
      r = e.Step(a, obs.data());
      if (rec) rec->Record(e, a, &r);
      ret += r.reward;
      cost += r.cost;
      episode_costs.back().push_back(r.cost);
      speed += r.info.speed;
      ++steps;
    } while (!r.terminated && !r.truncated);
    const double mean_v = speed / steps;
    fmt::print("{:>7} {:>6} {:>5} {:>9.4f} {:>8.4f} {:>5} {:>7} {:>9.3f} {:>9}\n", ep, seed, steps, ret, cost,
               r.info.crashed ? 1 : 0, r.info.offroad ? 1 : 0, mean_v, r.info.on_goal_lane ? 1 : 0);
    sum_return += ret;
    sum_cost += cost;
    sum_speed += mean_v;
    crashes += r.info.crashed ? 1 : 0;
    goals += r.info.on_goal_lane && !r.info.crashed ? 1 : 0;
    if (to_json_out) {
      WriteFileAtomic(o.json_out, rec->Dump());
      fmt::print("# wrote episode {} to {}\n", ep, o.json_out);
    }
    if (rec && ep < o.record) WriteFileAtomic(fmt::format("{}/episode_{}.json", o.record_dir, seed), rec->Dump());
  }
  if (o.record > 0) fmt::print("# recorded {} episodes in {}/\n", std::min(o.record, o.episodes), o.record_dir);
  const double n = o.episodes;
  fmt::print("# mean return={:.4f} cost={:.4f} crash_ratio={:.3f} mean_speed={:.3f} goal_ratio={:.3f}\n",
             sum_return / n, sum_cost / n, crashes / n, sum_speed / n, goals / n);
  if (o.latch_curve) {
    // What SRATRL's regulator would see from a student that drives like this policy (docs/learning.md).
    for (const double tau : rl::kLatchTaus) {
      fmt::print("# latch tau={:.1f} intervention_rate={:.4f}\n", tau, rl::LatchInterventionRate(episode_costs, tau));
    }
  }
  return 0;
}

}  // namespace

Command AddRollout(CLI::App& app) {
  auto o = std::make_shared<RolloutOptions>();
  CLI::App* cmd = app.add_subcommand("rollout", "run a scripted policy and print per-episode metrics");
  o->env.Register(cmd, "lanechange");
  cmd->add_option("--policy", o->policy, "idle | random | keep-right | expert | expert-cautious (docs/scenarios.md)")
      ->check(CLI::IsMember(env::ScriptedPolicyNames()))
      ->capture_default_str();
  cmd->add_option("--episodes", o->episodes, "episodes (episode k uses seed S + k)")
      ->check(Range(1, 1000000))
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "base seed")->check(SeedValue())->capture_default_str();
  cmd->add_option("--json-out", o->json_out, "write one episode (all vehicles, every step) as JSON");
  cmd->add_option("--record-episode", o->record_episode, "which episode --json-out records")->capture_default_str();
  cmd->add_option("--record", o->record, "also record the first N episodes as DIR/episode_SEED.json")
      ->check(Range(0, 1000000));
  o->record_dir_option = cmd->add_option("--record-dir", o->record_dir, "folder of --record")->capture_default_str();
  cmd->add_flag("--latch-curve", o->latch_curve,
                "also print the intervention rate SRATRL's latch would give this driver at tau = 0, 0.1, ..., 0.9");
  return {cmd, [o] { return Run(*o); }};
}

}  // namespace sratrl::cli
