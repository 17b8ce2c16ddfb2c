// Google Benchmark micro-benchmarks of the simulator: env steps (random actions, resets included) for the
// configurations of issue #2, one simulation frame, and batched stepping. Run:
//   ./build/bench/sim_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "sratrl/core/rng.h"
#include "sratrl/env/batched_env.h"
#include "sratrl/env/registry.h"

namespace {

using sratrl::env::EnvConfig;

EnvConfig Config(int which) {
  EnvConfig c = sratrl::env::ScenarioDefaults(which == 2 ? "lanechange" : "highway-v0");
  if (which == 1) {  // 50 cars at 10 Hz simulation, 1 Hz policy
    c.simulation_frequency = 10;
  }
  return c;
}

const char* kNames[] = {"highway-v0 (15 Hz, 50 cars)", "highway-v0 50 cars 10 Hz / 1 Hz", "lanechange medium"};

void BM_EnvStep(benchmark::State& state) {
  const EnvConfig c = Config(static_cast<int>(state.range(0)));
  sratrl::env::HighwayEnv env(c);
  sratrl::Pcg64 rng(1);
  std::vector<float> obs(static_cast<std::size_t>(env.obs_size()));
  std::uint64_t seed = 0;
  env.Reset(seed, obs.data());
  for (auto _ : state) {
    const auto r = env.Step(static_cast<int>(rng.Integers(5)), obs.data());
    if (r.terminated || r.truncated) env.Reset(++seed, obs.data());
  }
  state.SetLabel(kNames[state.range(0)]);
  state.counters["env_steps_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_EnvStep)->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);

void BM_BatchedStep(benchmark::State& state) {
  const EnvConfig c = Config(1);
  const int threads = static_cast<int>(state.range(0)), envs = 8 * threads;
  sratrl::env::BatchedEnv batch(c, envs, 0, threads);
  batch.Reset();
  sratrl::Pcg64 rng(2);
  std::vector<int> actions(static_cast<std::size_t>(envs));
  for (auto _ : state) {
    for (int& a : actions) a = static_cast<int>(rng.Integers(5));
    batch.Step(actions);
  }
  state.counters["env_steps_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * envs, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_BatchedStep)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond)->UseRealTime();

void BM_Frame(benchmark::State& state) {
  EnvConfig c = Config(1);
  c.math = state.range(0) ? "exact" : "simd";
  sratrl::env::HighwayEnv env(c);
  env.Reset(3);
  const sratrl::sim::World start = env.world();
  sratrl::sim::World world = start;
  int frames = 0;
  for (auto _ : state) {
    world.Frame();
    if (++frames == 400) {  // back to the initial traffic every 40 s of simulated time (copy cost amortised)
      world = start;
      frames = 0;
    }
  }
  state.SetLabel(c.math);
  state.counters["vehicle_frames_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * world.traffic().size(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Frame)->Arg(0)->Arg(1)->Unit(benchmark::kNanosecond);

}  // namespace

BENCHMARK_MAIN();
