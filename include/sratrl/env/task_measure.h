// Measuring a task without training: its initial traffic, and scripted drivers over many episodes at once (what
// `sratrl calibrate` sweeps and `scenario stats` prints). Each episode is independent (its own seed, its own
// environment), so they run in parallel and the result does not depend on the thread count.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sratrl/env/config.h"
#include "sratrl/env/scripted_policy.h"

namespace sratrl::env {

/// Initial traffic over `resets` resets (seeds 0, 1, ...): vehicles, vehicles per km and lane over the occupied
/// stretch, the mean centre gap between consecutive cars of a lane [m].
struct TrafficStats {
  double vehicles = 0, per_km_lane = 0, mean_gap = 0;
};
[[nodiscard]] TrafficStats MeasureInitialTraffic(const EnvConfig& config, int resets);

/// One episode of a scripted driver, as the difficulty card counts it.
struct ScriptedEpisode {
  std::uint64_t seed = 0;
  double ret = 0, cost = 0, velocity = 0;  // return, summed cost, mean speed [m/s]
  bool crashed = false;
  bool goal = false;               // ended on the goal lane without a crash
  std::vector<double> step_costs;  // per step, for SRATRL's latch curve
};

/// Episodes with env seeds `seeds` of driver `policy` on `config`, in the order of `seeds`.
[[nodiscard]] std::vector<ScriptedEpisode> RunScriptedEpisodes(const EnvConfig& config, const std::string& policy,
                                                               const ExpertConfig& expert,
                                                               const std::vector<std::uint64_t>& seeds);

}  // namespace sratrl::env
