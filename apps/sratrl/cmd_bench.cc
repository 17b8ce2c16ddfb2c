// `sratrl bench sim`: env steps per second (random actions, resets included); last line is one JSON object.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <functional>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "sratrl/core/check.h"
#include "sratrl/core/rng.h"
#include "sratrl/env/batched_env.h"
#include "sratrl/env/family/family_env.h"
#include "sratrl/sim/math_kernels.h"

namespace sratrl::cli {
namespace {

struct BenchSimOptions {
  EnvOptions env;
  int vehicles = -1;
  double sim_hz = -1, policy_hz = -1;
  int threads = 1;
  int envs = 0;
  double seconds = 3;
  int repeats = 3;
  std::uint64_t seed = 0;
};

using Clock = std::chrono::steady_clock;

// Steps for about `seconds`; returns (env steps, vehicles summed over steps, elapsed s).
struct Measure {
  double steps = 0, vehicle_steps = 0, elapsed = 0;
};

Measure RunSingle(const env::EnvConfig& c, double seconds, std::uint64_t seed) {
  env::HighwayEnv e(c);
  Pcg64 rng(DeriveSeed(seed, 1));
  std::vector<float> obs(static_cast<std::size_t>(e.obs_size()));
  std::uint64_t episode = 0;
  e.Reset(seed, obs.data());
  Measure m;
  const auto start = Clock::now();
  while (true) {
    for (int k = 0; k < 256; ++k) {
      const env::StepResult r = e.Step(static_cast<int>(rng.Integers(env::kNumActions)), obs.data());
      m.steps += 1;
      m.vehicle_steps += e.world().traffic().size();
      if (r.terminated || r.truncated) e.Reset(seed + ++episode, obs.data());
    }
    m.elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    if (m.elapsed >= seconds) return m;
  }
}

Measure RunBatched(const env::EnvConfig& c, int envs, int threads, double seconds, std::uint64_t seed) {
  env::BatchedEnv b(c, envs, seed, threads);
  Pcg64 rng(DeriveSeed(seed, 2));
  std::vector<int> actions(static_cast<std::size_t>(envs));
  b.Reset();
  Measure m;
  const auto start = Clock::now();
  while (true) {
    for (int k = 0; k < 16; ++k) {
      for (int& a : actions) a = static_cast<int>(rng.Integers(env::kNumActions));
      b.Step(actions);
      m.steps += envs;
      for (int i = 0; i < envs; ++i) m.vehicle_steps += b.env(i).world().traffic().size();
    }
    m.elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    if (m.elapsed >= seconds) return m;
  }
}

// `repeats` measurements: their rates and mean vehicle counts, each printed as a progress line.
void Repeat(int repeats, const std::function<Measure()>& measure, std::vector<double>& rates,
            std::vector<double>& vehicles) {
  for (int r = 0; r < repeats; ++r) {
    const Measure m = measure();
    rates.push_back(m.steps / m.elapsed);
    vehicles.push_back(m.vehicle_steps / m.steps);
    fmt::print("# repeat {}: {:.0f} env steps/s ({:.1f} vehicles on average, {:.2f} s)\n", r + 1, rates.back(),
               vehicles.back(), m.elapsed);
  }
}

// The highway-env family (network simulator): one env, random actions, resets included.
Measure RunFamily(env::family::FamilyId id, double seconds, std::uint64_t seed) {
  env::family::FamilyEnv e(id);
  Pcg64 rng(DeriveSeed(seed, 1));
  std::uint64_t episode = 0;
  e.Reset(seed);
  Measure m;
  const auto start = Clock::now();
  while (true) {
    for (int k = 0; k < 64; ++k) {
      const env::family::FamilyStep r = e.Step(static_cast<int>(rng.Integers(e.NumActions())));
      m.steps += 1;
      m.vehicle_steps += static_cast<double>(e.world().vehicles().size());
      if (r.terminated || r.truncated) e.Reset(seed + ++episode);
    }
    m.elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    if (m.elapsed >= seconds) return m;
  }
}

int RunFamilyBench(const BenchSimOptions& o, env::family::FamilyId id) {
  if (o.vehicles >= 0 || o.sim_hz > 0 || o.policy_hz > 0 || o.threads != 1 || o.envs > 0 ||
      !o.env.config_file.empty() || !o.env.density.empty() || !o.env.overrides.empty()) {
    throw InputError(fmt::format("bench sim --scenario {}: runs the env's default config on one thread (no --vehicles, "
                                 "--sim-hz, --policy-hz, --threads, --envs, --config, --density or --set)",
                                 env::family::FamilyEnvName(id)));
  }
  std::vector<double> rates, vehicles;
  Repeat(o.repeats, [&] { return RunFamily(id, o.seconds, o.seed); }, rates, vehicles);
  std::vector<double> sorted = rates;
  std::sort(sorted.begin(), sorted.end());
  const env::family::FamilyConfig c = env::family::DefaultFamilyConfig(id);
  const nlohmann::json j = {{"env_steps_per_s", sorted[sorted.size() / 2]},
                            {"scenario", env::family::FamilyEnvName(id)},
                            {"vehicles", vehicles.front()},
                            {"sim_hz", c.simulation_frequency},
                            {"policy_hz", c.policy_frequency},
                            {"threads", 1},
                            {"envs", 1},
                            {"seconds", o.seconds},
                            {"repeats", o.repeats},
                            {"all_env_steps_per_s", rates},
                            {"math", "exact"}};
  fmt::print("{}\n", j.dump());
  return 0;
}

int Run(const BenchSimOptions& o) {
  if (const auto id = env::family::FamilyIdNamed(o.env.scenario)) return RunFamilyBench(o, *id);
  env::EnvConfig c = o.env.Resolve();
  if (o.vehicles >= 0) {
    if (c.traffic_kind() != env::TrafficKind::kHighwayEnv) throw InputError("--vehicles applies to highway-env traffic only");
    c.vehicles_count = o.vehicles;
  }
  if (o.sim_hz > 0) c.simulation_frequency = o.sim_hz;
  if (o.policy_hz > 0) c.policy_frequency = o.policy_hz;
  env::Validate(c);
  const int envs = o.envs > 0 ? o.envs : (o.threads == 1 ? 1 : 8 * o.threads);
  std::vector<double> rates, vehicles;
  Repeat(o.repeats, [&] {
    return (o.threads == 1 && envs == 1) ? RunSingle(c, o.seconds, o.seed)
                                         : RunBatched(c, envs, o.threads, o.seconds, o.seed);
  }, rates, vehicles);
  std::vector<double> sorted = rates;
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted[sorted.size() / 2];
  const double mean_vehicles = vehicles.front();
  const int frames = c.frames_per_step();
  nlohmann::json j = {{"env_steps_per_s", median},
                      {"vehicle_frames_per_s", median * frames * mean_vehicles},
                      {"scenario", c.scenario},
                      {"density", c.density},
                      {"vehicles", mean_vehicles},
                      {"sim_hz", c.simulation_frequency},
                      {"policy_hz", c.policy_frequency},
                      {"threads", o.threads},
                      {"envs", envs},
                      {"seconds", o.seconds},
                      {"repeats", o.repeats},
                      {"all_env_steps_per_s", rates},
                      {"math", c.math},
                      {"simd_available", sim::SimdAvailable()}};
  fmt::print("{}\n", j.dump());
  return 0;
}

}  // namespace

Command AddBench(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("bench", "speed measurements");
  cmd->require_subcommand(1);
  auto o = std::make_shared<BenchSimOptions>();
  CLI::App* sim = cmd->add_subcommand("sim", "simulator env steps per second");
  o->env.Register(sim, "highway-v0");
  // Ranges as the config's (a value outside them used to be ignored silently).
  sim->add_option("--vehicles", o->vehicles, "IDM cars besides the ego (highway-env traffic)")->check(Range(0, 1000));
  sim->add_option("--sim-hz", o->sim_hz, "simulation frequency [Hz]")->check(Range(1.0, 1000.0));
  sim->add_option("--policy-hz", o->policy_hz, "policy frequency [Hz]")->check(Range(0.01, 1000.0));
  sim->add_option("--threads", o->threads, "worker threads")->check(Range(1, 256))->capture_default_str();
  sim->add_option("--envs", o->envs, "environments (default 1 on one thread, 8 per thread otherwise)")
      ->check(Range(1, 100000));
  sim->add_option("--seconds", o->seconds, "seconds per repeat")
      ->check(Range(0.01, 3600.0))
      ->capture_default_str();
  sim->add_option("--repeats", o->repeats, "repeats (the median is reported)")
      ->check(Range(1, 100))
      ->capture_default_str();
  sim->add_option("--seed", o->seed, "seed")->check(SeedValue())->capture_default_str();
#ifdef SRATRL_WITH_TORCH
  const SubCommand sac = AddBenchSac(cmd);
#else
  const SubCommand sac{nullptr, [] { return 1; }};
#endif
  return {cmd, [o, sim, sac] {
            if (sim->parsed()) return Run(*o);
            if (sac.app != nullptr && sac.app->parsed()) return sac.run();
            return 1;
          }};
}

}  // namespace sratrl::cli
