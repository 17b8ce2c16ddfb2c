#include "sratrl/env/task_measure.h"

#include <algorithm>
#include <memory>

#include "sratrl/env/highway_env.h"
#include "sratrl/env/parallel_chunks.h"

namespace sratrl::env {

TrafficStats MeasureInitialTraffic(const EnvConfig& c, int resets) {
  HighwayEnv e(c);
  double vehicles = 0, per_km_lane = 0, gap_sum = 0;
  long gaps = 0;
  for (int k = 0; k < resets; ++k) {
    e.Reset(static_cast<std::uint64_t>(k));
    const auto& t = e.world().traffic();
    vehicles += t.size();
    std::vector<std::vector<double>> xs(static_cast<std::size_t>(c.lanes));
    for (int i = 0; i < t.size(); ++i) xs[static_cast<std::size_t>(t.lane[i])].push_back(t.x[i]);
    double lo = t.x[0], hi = t.x[0];
    for (int i = 0; i < t.size(); ++i) lo = std::min(lo, t.x[i]), hi = std::max(hi, t.x[i]);
    per_km_lane += t.size() / ((hi - lo) / 1000.0) / c.lanes;
    for (auto& lane : xs) {
      std::sort(lane.begin(), lane.end());
      for (std::size_t j = 1; j < lane.size(); ++j) gap_sum += lane[j] - lane[j - 1], ++gaps;
    }
  }
  return {vehicles / resets, per_km_lane / resets, gaps ? gap_sum / static_cast<double>(gaps) : 0.0};
}

std::vector<ScriptedEpisode> RunScriptedEpisodes(const EnvConfig& config, const std::string& policy,
                                                 const ExpertConfig& expert, const std::vector<std::uint64_t>& seeds) {
  (void)MakeScriptedPolicy(policy, expert);  // an unknown name fails here, on the caller's thread
  std::vector<ScriptedEpisode> out(seeds.size());
  auto episode = [&](std::size_t k) {
    HighwayEnv e(config);
    const std::unique_ptr<ScriptedPolicy> driver = MakeScriptedPolicy(policy, expert);
    std::vector<float> obs(static_cast<std::size_t>(e.obs_size()));
    ScriptedEpisode& ep = out[k];
    ep.seed = seeds[k];
    e.Reset(ep.seed, obs.data());
    driver->BeginEpisode(ep.seed);
    StepResult r;
    double speed = 0;
    do {
      r = e.Step(driver->Act(e), obs.data());
      ep.ret += r.reward;
      ep.cost += r.cost;
      ep.step_costs.push_back(r.cost);
      speed += r.info.speed;
    } while (!r.terminated && !r.truncated);
    ep.velocity = speed / static_cast<double>(ep.step_costs.size());
    ep.crashed = r.info.crashed;
    ep.goal = r.info.on_goal_lane && !r.info.crashed;
  };
  ParallelChunks(seeds.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t k = begin; k < end; ++k) episode(k);
  });
  return out;
}

}  // namespace sratrl::env
