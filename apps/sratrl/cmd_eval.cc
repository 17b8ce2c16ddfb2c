// `sratrl eval` (the paper's four metrics of a trained policy) and `sratrl export` (TorchScript).
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "sratrl/core/atomic_file.h"
#include "sratrl/core/check.h"
#include "sratrl/core/stats.h"
#include "sratrl/env/registry.h"
#include "sratrl/ngsim/replay_scene.h"
#include "sratrl/env/scripted_policy.h"
#include "sratrl/rl/guidance.h"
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
  std::vector<std::string> ngsim;  // recorded windows instead of the synthetic traffic
  std::vector<std::string> overrides;  // --set KEY=VALUE on the evaluation env
  int raw_egos = 20;                   // raw NGSIM files: recorded vehicles taken as the ego, spread over the candidates
  double raw_duration = 10;            // raw NGSIM files: window length [s]
  bool pure_replay = false;
  bool replace = false;  // replace the run's recorded evaluation even when its protocol differs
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

// The paper's four metrics over replay episodes with 95 % intervals (t over episodes; Wilson for ratios), plus the
// replay's own counts.
nlohmann::json ReplaySummary(const std::vector<const rl::ReplayEpisode*>& eps) {
  std::vector<double> ret, cost, vel, per_step, steps, switches;
  std::size_t crashes = 0, by_replayed = 0, goals = 0, on_goal = 0, expired = 0;
  for (const rl::ReplayEpisode* e : eps) {
    ret.push_back(e->result.ret);
    cost.push_back(e->result.cost);
    vel.push_back(e->result.velocity);
    per_step.push_back(e->result.ret / e->result.steps);
    steps.push_back(e->result.steps);
    switches.push_back(e->switches);
    crashes += e->result.crashed ? 1 : 0;
    by_replayed += e->cause == env::CrashCause::kReplayed ? 1 : 0;
    goals += e->result.goal ? 1 : 0;
    on_goal += e->started_on_goal ? 1 : 0;
    expired += static_cast<std::size_t>(e->expired);
  }
  return {{"episodes", eps.size()},
          {"average_reward", IntervalJson(MeanInterval(ret))},
          {"average_cost", IntervalJson(MeanInterval(cost))},
          {"crash_ratio", IntervalJson(WilsonInterval(crashes, eps.size()))},
          {"average_velocity", IntervalJson(MeanInterval(vel))},
          {"goal_ratio", IntervalJson(WilsonInterval(goals, eps.size()))},
          {"reward_per_step", IntervalJson(MeanInterval(per_step))},
          {"steps", IntervalJson(MeanInterval(steps))},
          {"switches_per_episode", IntervalJson(MeanInterval(switches))},
          {"crashes", crashes},
          {"crashes_caused_by_replayed_cars", by_replayed},
          {"started_on_goal_lane", on_goal},
          {"expired_tracks", expired}};
}

// A run's recorded evaluation (RUN/eval_*.json, what report reads) is replaced only by one of the same protocol (the
// keys of `protocol`), or with --replace: a casual evaluation of other size goes to --out.
void RefuseReplacingRecordedEvaluation(const std::string& json_path, const nlohmann::json& protocol, bool replace) {
  if (replace || !std::filesystem::exists(json_path)) return;
  nlohmann::json recorded;
  try {
    recorded = nlohmann::json::parse(ReadFile(json_path));
  } catch (const nlohmann::json::exception&) {
    throw InputError(fmt::format("'{}' is not valid JSON: pass --replace to overwrite it, or --out for another file",
                                 json_path));
  }
  std::vector<std::string> diffs;
  for (const auto& [key, value] : protocol.items()) {
    const nlohmann::json was = recorded.is_object() && recorded.contains(key) ? recorded[key] : nlohmann::json();
    if (was != value) diffs.push_back(fmt::format("{} {} -> {}", key, was.dump(), value.dump()));
  }
  if (diffs.empty()) return;
  throw InputError(fmt::format("'{}' holds the run's recorded evaluation, and this one differs in protocol ({}): give "
                               "--out PATH to write it elsewhere, or --replace to replace the recorded one",
                               json_path, fmt::join(diffs, ", ")));
}

const char* CauseName(env::CrashCause c) {
  return c == env::CrashCause::kNone ? "none" : c == env::CrashCause::kEgo ? "ego" : "replayed";
}

// eval --ngsim: every window in both episode modes (the recording's length; continued to the task's duration).
int RunReplayEval(const EvalOptions& o, const rl::EvalPolicy& policy, const env::EnvConfig& base,
                  const std::string& out_base) {
  std::vector<std::shared_ptr<const ngsim::ReplayScene>> scenes;
  for (const std::string& f : ngsim::ListWindows(o.ngsim)) {
    if (std::filesystem::path(f).extension() == ".xml") {
      scenes.push_back(std::make_shared<ngsim::ReplayScene>(ngsim::BuildReplayScene(ngsim::LoadCommonRoad(f))));
      continue;
    }
    // Raw NGSIM columns: one window, each of up to --raw-egos recorded vehicles in turn as the ego.
    ngsim::RawOptions raw_options;
    raw_options.smooth = true;
    const ngsim::RawData raw = ngsim::LoadNgsimRaw(f, raw_options);
    ngsim::RawReplayOptions window;
    window.duration = o.raw_duration;
    const std::vector<int> egos = ngsim::RawEgoCandidates(raw, window);
    if (egos.empty()) throw InputError(fmt::format("{}: no vehicle is on the road throughout a {} s window", f, o.raw_duration));
    const std::size_t n = std::min(egos.size(), static_cast<std::size_t>(o.raw_egos));
    const std::string stem = std::filesystem::path(f).stem().string();
    for (std::size_t k = 0; k < n; ++k) {
      const int id = egos[k * egos.size() / n];
      scenes.push_back(std::make_shared<ngsim::ReplayScene>(
          ngsim::BuildRawReplayScene(raw, id, fmt::format("{}#{}", stem, id), window)));
    }
  }
  if (o.out.empty()) {
    RefuseReplacingRecordedEvaluation(out_base + ".json",
                                      {{"policy", o.policy.empty() ? "trained" : o.policy},
                                       {"actions", o.sample ? "sampled" : "greedy"},
                                       {"windows", scenes.size()},
                                       {"seeds", o.seeds},
                                       {"reactive", !o.pure_replay}},
                                      o.replace);
  }
  std::string csv = "mode,window,seed,return,cost,crashed,crash_cause,velocity,steps,goal,started_on_goal,switches,"
                    "expired,duration,lanes\n";
  nlohmann::json j = {{"run", o.run},
                      {"policy", o.policy.empty() ? "trained" : o.policy},
                      {"actions", o.sample ? "sampled" : "greedy"},
                      {"windows", scenes.size()},
                      {"seeds", o.seeds},
                      {"reactive", !o.pure_replay},
                      {"long_window_s", 4.8}};
  for (const bool cont : {false, true}) {
    env::ReplayOptions opt;
    opt.continue_after_end = cont;
    opt.reactive = !o.pure_replay;
    const auto eps = rl::EvaluateReplay(policy, base, scenes, opt, o.seeds);
    const char* mode = cont ? "continue" : "recording";
    std::vector<const rl::ReplayEpisode*> all, long_only;
    for (const auto& e : eps) {
      all.push_back(&e);
      if (e.duration >= 4.8 - 1e-9) long_only.push_back(&e);
      csv += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", mode, e.window, e.result.seed / 1000000,
                         e.result.ret, e.result.cost, e.result.crashed ? 1 : 0, CauseName(e.cause), e.result.velocity,
                         e.result.steps, e.result.goal ? 1 : 0, e.started_on_goal ? 1 : 0, e.switches, e.expired,
                         e.duration, e.lanes);
    }
    j[mode] = {{"all", ReplaySummary(all)}, {"long", ReplaySummary(long_only)}};
    const nlohmann::json& a = j[mode]["all"];
    fmt::print("ngsim ({}, {} windows x {} seeds): reward {:.3f}, cost {:.3f}, crash {:.3f} ({} by replayed cars), "
               "velocity {:.2f}, goal {:.3f}, switches {:.2f}/episode\n",
               mode, scenes.size(), o.seeds.size(), a["average_reward"]["mean"].get<double>(),
               a["average_cost"]["mean"].get<double>(), a["crash_ratio"]["mean"].get<double>(),
               a["crashes_caused_by_replayed_cars"].get<int>(), a["average_velocity"]["mean"].get<double>(),
               a["goal_ratio"]["mean"].get<double>(), a["switches_per_episode"]["mean"].get<double>());
  }
  WriteFileAtomic(out_base + ".csv", csv);
  WriteFileAtomic(out_base + ".json", j.dump(2) + "\n");
  fmt::print("# wrote {}.csv and {}.json\n", out_base, out_base);
  return 0;
}

int RunEval(const EvalOptions& o) {
  if (o.run.empty() == o.policy.empty()) throw InputError("give exactly one of --run and --policy");
  RefuseDuplicates("--seeds", o.seeds);
  if (!o.policy.empty() && o.sample) {
    throw InputError("--sample samples a trained policy's actions: a scripted --policy has none to sample");
  }
  if (!o.record_dir.empty() && o.record == 0) throw InputError("--record-dir names the folder of --record N: give both");
  const bool greedy = !o.sample;
  std::unique_ptr<rl::FrozenPolicy> trained;
  env::EnvConfig env = env::ScenarioDefaults(o.scenario.empty() ? "lanechange" : o.scenario);
  if (!o.run.empty()) {
    trained = std::make_unique<rl::FrozenPolicy>(o.run);
    if (o.scenario.empty()) env = trained->info().env;
  }
  if (!o.density.empty()) env::ApplyDensityPreset(&env, o.density);
  for (const std::string& kv : o.overrides) env::ApplyOverride(&env, kv);
  env::Validate(env);
  if (!o.ngsim.empty()) {
    if (o.out.empty() && o.run.empty()) throw InputError("--out is required with --policy");
    if (o.record > 0) throw InputError("--record is not available with --ngsim");
    const auto policy = trained ? rl::TrainedPolicy(*trained, greedy) : rl::ScriptedPolicy(o.policy);
    return RunReplayEval(o, policy, env, o.out.empty() ? o.run + "/eval_ngsim" : o.out);
  }
  if (o.out.empty() && o.run.empty()) throw InputError("--out is required with --policy");
  const std::string base = o.out.empty() ? o.run + "/eval_" + env.scenario + "_" + env.density : o.out;
  if (o.out.empty()) {
    RefuseReplacingRecordedEvaluation(base + ".json",
                                      {{"policy", o.policy.empty() ? "trained" : o.policy},
                                       {"actions", greedy ? "greedy" : "sampled"},
                                       {"episodes_per_seed", o.episodes},
                                       {"seeds", o.seeds}},
                                      o.replace);
  }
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
  // What SRATRL's regulator would see from this policy: the latch's teacher share at tau = 0, 0.1, ..., 0.9.
  std::vector<std::vector<double>> step_costs;
  for (const auto& x : results) step_costs.push_back(x.step_costs);
  std::vector<double> latch;
  for (const double tau : rl::kLatchTaus) latch.push_back(rl::LatchInterventionRate(step_costs, tau));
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
                            {"goal_ratio", {{"mean", mg.mean}, {"std", mg.std}, {"per_seed", goal}}},
                            {"latch", latch}};
  WriteFileAtomic(base + ".csv", csv);
  WriteFileAtomic(base + ".json", j.dump(2) + "\n");
  fmt::print(
      "{} {} ({}, {} x {} episodes): reward {:.3f} +- {:.3f}, cost {:.3f} +- {:.3f}, crash {:.3f} +- {:.3f}, "
      "velocity {:.2f} +- {:.2f}, goal {:.3f} +- {:.3f}\n",
      env.scenario, env.density, o.policy.empty() ? (greedy ? "greedy" : "sampled") : o.policy, o.seeds.size(),
      o.episodes, mr.mean, mr.std, mc.mean, mc.std, mk.mean, mk.std, mv.mean, mv.std, mg.mean, mg.std);
  fmt::print("# latch curve (teacher share at tau = 0, 0.1, ..., 0.9): {:.3f}\n", fmt::join(latch, " "));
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
  cmd->add_option("--out", o->out,
                  "output path without extension (default: RUN/eval_SCENARIO_DENSITY, the run's recorded evaluation, "
                  "replaced only by one of the same episodes, seeds and actions)");
  cmd->add_flag("--replace", o->replace,
                "replace the run's recorded evaluation even when this one has other episodes, seeds or actions");
  cmd->add_option("--record", o->record, "record the first N episodes as episode JSON (sratrl render / view)")
      ->check(Range(0, 1000000));
  cmd->add_option("--record-dir", o->record_dir, "folder of the recordings (default: OUT_episodes)");
  cmd->add_option("--ngsim", o->ngsim,
                  "recorded US-101 windows (CommonRoad .xml files or folders): evaluate on their replay instead "
                  "(both episode modes; default out RUN/eval_ngsim)");
  cmd->add_flag("--pure-replay", o->pure_replay, "--ngsim: recorded cars never switch to IDM/MOBIL");
  cmd->add_option("--raw-egos", o->raw_egos, "--ngsim raw NGSIM files (.csv/.txt): vehicles taken as the ego")
      ->check(Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--raw-duration", o->raw_duration, "--ngsim raw NGSIM files: window length in seconds")
      ->check(Range(1.0, 3600.0))
      ->capture_default_str();
  cmd->add_option("--set", o->overrides, "KEY=VALUE override of the evaluation env (e.g. target_speeds=[0,5,10])");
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

nlohmann::json IntervalJson(const Interval& i) { return {{"mean", i.mean}, {"lo", i.lo}, {"hi", i.hi}, {"n", i.n}}; }

}  // namespace sratrl::cli
