// `sratrl eval` (the paper's four metrics of a trained policy) and `sratrl export` (TorchScript).
#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "sratrl/core/atomic_file.h"
#include "sratrl/core/check.h"
#include "sratrl/env/registry.h"
#include "sratrl/env/scripted_policy.h"
#include "sratrl/rl/policy_io.h"

namespace sratrl::cli {
namespace {

struct EvalOptions {
  std::string run;
  std::string policy;
  std::string density;
  std::string scenario;
  int episodes = 100;
  std::vector<std::uint64_t> seeds = {0, 1, 2};
  bool sample = false;
  std::string out;
  int record = 0;
  std::string record_dir;
};

struct MeanStd {
  double mean = 0, std = 0;
};

MeanStd Stats(const std::vector<double>& v) {
  MeanStd m;
  for (const double x : v) m.mean += x;
  m.mean /= static_cast<double>(v.size());
  for (const double x : v) m.std += (x - m.mean) * (x - m.mean);
  m.std = std::sqrt(m.std / static_cast<double>(v.size()));  // population std over seeds
  return m;
}

int RunEval(const EvalOptions& o) {
  if (o.run.empty() == o.policy.empty()) throw InputError("give exactly one of --run and --policy");
  const bool greedy = !o.sample;
  std::unique_ptr<rl::FrozenPolicy> trained;
  env::EnvConfig env = env::ScenarioDefaults(o.scenario.empty() ? "lanechange" : o.scenario);
  if (!o.run.empty()) {
    trained = std::make_unique<rl::FrozenPolicy>(o.run);
    if (o.scenario.empty()) env = trained->info().env;
  }
  if (!o.density.empty()) env::ApplyOverride(&env, "density=" + o.density);
  rl::EvalRecording recording{o.record, {}};
  const auto results = trained ? rl::EvaluateEpisodes(*trained, env, o.seeds, o.episodes, greedy, &recording)
                               : rl::EvaluateEpisodes(rl::ScriptedPolicy(o.policy), env, o.seeds, o.episodes, &recording);
  std::string csv = "seed,episode_seed,return,cost,crashed,velocity,steps,goal\n";
  std::vector<double> ret, cost, crash, vel, goal;
  for (std::size_t s = 0; s < o.seeds.size(); ++s) {
    double r = 0, c = 0, k = 0, v = 0, g = 0;
    for (int e = 0; e < o.episodes; ++e) {
      const auto& x = results[s * static_cast<std::size_t>(o.episodes) + static_cast<std::size_t>(e)];
      csv += fmt::format("{},{},{},{},{},{},{},{}\n", o.seeds[s], x.seed, x.ret, x.cost, x.crashed ? 1 : 0,
                         x.velocity, x.steps, x.goal ? 1 : 0);
      g += x.goal ? 1 : 0;
      r += x.ret;
      c += x.cost;
      k += x.crashed ? 1 : 0;
      v += x.velocity;
    }
    const double n = o.episodes;
    ret.push_back(r / n);
    cost.push_back(c / n);
    crash.push_back(k / n);
    vel.push_back(v / n);
    goal.push_back(g / n);
  }
  const MeanStd mr = Stats(ret), mc = Stats(cost), mk = Stats(crash), mv = Stats(vel), mg = Stats(goal);
  const nlohmann::json j = {{"run", o.run},
                            {"scenario", env.scenario},
                            {"density", env.density},
                            {"episodes_per_seed", o.episodes},
                            {"seeds", o.seeds},
                            {"policy", o.policy.empty() ? "trained" : o.policy},
                            {"actions", greedy ? "greedy" : "sampled"},
                            {"average_reward", {{"mean", mr.mean}, {"std", mr.std}, {"per_seed", ret}}},
                            {"average_cost", {{"mean", mc.mean}, {"std", mc.std}, {"per_seed", cost}}},
                            {"crash_ratio", {{"mean", mk.mean}, {"std", mk.std}, {"per_seed", crash}}},
                            {"average_velocity", {{"mean", mv.mean}, {"std", mv.std}, {"per_seed", vel}}},
                            {"goal_ratio", {{"mean", mg.mean}, {"std", mg.std}, {"per_seed", goal}}}};
  if (o.out.empty() && o.run.empty()) throw InputError("--out is required with --policy");
  const std::string base = o.out.empty() ? o.run + "/eval_" + env.scenario + "_" + env.density : o.out;
  WriteFileAtomic(base + ".csv", csv);
  WriteFileAtomic(base + ".json", j.dump(2) + "\n");
  fmt::print(
      "{} {} ({}, {} x {} episodes): reward {:.3f} +- {:.3f}, cost {:.3f} +- {:.3f}, crash {:.3f} +- {:.3f}, "
      "velocity {:.2f} +- {:.2f}, goal {:.3f} +- {:.3f}\n",
      env.scenario, env.density, o.policy.empty() ? (greedy ? "greedy" : "sampled") : o.policy, o.seeds.size(),
      o.episodes, mr.mean, mr.std, mc.mean, mc.std, mk.mean, mk.std, mv.mean, mv.std, mg.mean, mg.std);
  fmt::print("# wrote {}.csv and {}.json\n", base, base);
  if (!recording.json.empty()) {
    const std::string dir = o.record_dir.empty() ? base + "_episodes" : o.record_dir;
    for (const auto& [seed, doc] : recording.json) WriteFileAtomic(fmt::format("{}/episode_{}.json", dir, seed), doc);
    fmt::print("# recorded {} episodes in {}/ (sratrl render / sratrl view)\n", recording.json.size(), dir);
  }
  return 0;
}

}  // namespace

Command AddEval(CLI::App& app) {
  auto o = std::make_shared<EvalOptions>();
  CLI::App* cmd = app.add_subcommand("eval", "evaluate a policy: average reward, cost, crash ratio, velocity");
  cmd->add_option("--run", o->run, "run directory (from sratrl train)");
  cmd->add_option("--policy", o->policy, "a scripted policy instead of a run: idle | random | keep-right | expert")
      ->check(CLI::IsMember(env::ScriptedPolicyNames()));
  cmd->add_option("--scenario", o->scenario, "evaluate on this scenario (default: the run's own)");
  cmd->add_option("--density", o->density, "low | medium | high (default: the run's)");
  cmd->add_option("--episodes", o->episodes, "episodes per seed")->check(Range(1, 1000000))->capture_default_str();
  cmd->add_option("--seeds", o->seeds, "evaluation seeds (episode k of seed s uses env seed s * 1e6 + k)")
      ->delimiter(',')
      ->check(SeedValue())
      ->capture_default_str();
  cmd->add_flag("--sample", o->sample, "sample actions from pi instead of the greedy argmax (default)");
  cmd->add_option("--out", o->out, "output path without extension (default: RUN/eval_SCENARIO_DENSITY)");
  cmd->add_option("--record", o->record, "record the first N episodes as episode JSON (sratrl render / view)")
      ->check(Range(0, 1000000));
  cmd->add_option("--record-dir", o->record_dir, "folder of the recordings (default: OUT_episodes)");
  return {cmd, [o] { return RunEval(*o); }};
}

Command AddExport(CLI::App& app) {
  auto run = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand("export", "write a trained policy as TorchScript (torch.jit.load in Python)");
  cmd->add_option("--run", *run, "run directory")->required();
  cmd->add_option("--out", *out, "output .pt file")->required();
  return {cmd, [run, out] {
            rl::FrozenPolicy policy(*run);
            rl::ExportTorchScript(policy.actor(), *out);
            fmt::print("wrote {}: forward(obs[B,{}]) -> logits[B,5]; probabilities(obs); act(obs)\n", *out,
                       policy.actor()->parameters().front().size(1));
            return 0;
          }};
}

}  // namespace sratrl::cli
