#include "sratrl/env/registry.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "sratrl/core/check.h"

namespace sratrl::env {
namespace {

EnvConfig HighwayV0() { return EnvConfig{}; }

EnvConfig HighwayFastV0() {
  EnvConfig c;
  c.scenario = "highway-fast-v0";
  c.simulation_frequency = 5;
  c.lanes = 3;
  c.vehicles_count = 20;
  c.duration = 30;
  c.ego_spacing = 1.5;
  c.other_collisions = false;
  return c;
}

// The paper's target task (sections III.B and VII.A).
EnvConfig LaneChange() {
  EnvConfig c;
  c.scenario = "lanechange";
  c.lane_width = 5.0;
  c.simulation_frequency = 10;
  c.policy_frequency = 1;
  c.duration = 30;
  c.traffic = "density";
  ApplyDensityPreset(&c, "medium");
  c.reward = "lanechange";
  c.offroad_terminal = true;
  // Down to 10 m/s: high-density traffic compresses to ~16 m/s, below highway-env's slowest target (20 m/s), and
  // a safe policy must be able to follow it (docs/scenarios.md, difficulty card).
  c.target_speeds = {10.0, 15.0, 20.0, 25.0, 30.0};
  return c;
}

// The target task calibrated so that the paper's reported outcomes are attainable by a privileged driver
// (issue #28; every choice and its measured reason in docs/scenarios.md, "lanechange-cal").
EnvConfig LaneChangeCal() {
  EnvConfig c = LaneChange();
  c.scenario = "lanechange-cal";
  // The leaders only: a follower's headway is its driver's, and with the rear cars counted even the privileged
  // planner pays 0.5-0.8 per episode (the paper's best row pays 0.09-0.16).
  c.cost_neighbours = "front";
  // Traffic that flows at the paper's speeds at every density (its velocities barely fall with density): desired
  // speeds 24-28 m/s instead of highway-env's 21-24, which IDM compresses to ~16 m/s at lanechange's high density.
  c.traffic_speed_min = 24.0;
  c.traffic_speed_max = 28.0;
  ApplyDensityPreset(&c, "medium");
  return c;
}

// The teacher's source task: same road, observation and actions, sparser and shorter traffic, no goal lane,
// intrinsic displacement reward only (paper eq. 3).
EnvConfig Source() {
  EnvConfig c = LaneChange();
  c.scenario = "source";
  ApplyDensityPreset(&c, "low");
  c.traffic_behind = 100;
  c.traffic_ahead = 300;
  c.reward = "intrinsic";
  return c;
}

// Spacing d = d_s + v / zeta at v = 22.5 m/s: low 85 m, medium 57 m, high 40 m centre to centre (about 12, 17.5
// and 25 vehicles per km and lane). See docs/scenarios.md.
const std::vector<DensityPreset>& LaneChangeDensities() {
  static const std::vector<DensityPreset> presets = {{"low", 40.0, 0.5}, {"medium", 25.0, 0.7}, {"high", 12.0, 0.8}};
  return presets;
}

// Calibrated (docs/scenarios.md, "lanechange-cal"): one safety distance d_s, the density set by zeta alone (the
// paper: "a larger zeta results in a smaller vehicle spacing"); at 26 m/s 102, 73 and 52 m centre to centre.
const std::vector<DensityPreset>& CalibratedDensities() {
  static const std::vector<DensityPreset> presets = {{"low", 15.0, 0.3}, {"medium", 15.0, 0.45}, {"high", 15.0, 0.7}};
  return presets;
}

}  // namespace

const std::vector<ScenarioInfo>& Scenarios() {
  static const std::vector<ScenarioInfo> scenarios = {
      {"highway-v0", "highway-env's highway-v0, exactly (4 lanes, 50 cars, 15 Hz sim, 1 Hz policy, 40 s)", HighwayV0, {}},
      {"highway-fast-v0", "highway-env's highway-fast-v0 (3 lanes, 20 cars, 5 Hz, ego-only collisions)", HighwayFastV0,
       {}},
      {"lanechange", "paper target task: reach the rightmost lane; reward w_s r_s + w_e r_e + w_g r_g, THW cost",
       LaneChange, LaneChangeDensities()},
      {"lanechange-cal",
       "the target task calibrated so the paper's reported outcomes are attainable (THW cost of the leaders; "
       "docs/scenarios.md)",
       LaneChangeCal, CalibratedDensities()},
      {"source", "paper source task for the teacher: sparse traffic, intrinsic reward |p_t - p_t-1|", Source, {}},
  };
  return scenarios;
}

const std::vector<DensityPreset>& ScenarioDensityPresets(const std::string& scenario) {
  for (const auto& s : Scenarios()) {
    if (s.name == scenario && !s.densities.empty()) return s.densities;
  }
  return LaneChangeDensities();  // scenarios without a table of their own (and hand-built configs)
}

std::vector<std::string> ScenarioNames() {
  std::vector<std::string> names;
  for (const auto& s : Scenarios()) names.push_back(s.name);
  return names;
}

EnvConfig ScenarioDefaults(const std::string& name) {
  for (const auto& s : Scenarios()) {
    if (s.name == name) return s.make();
  }
  throw InputError(fmt::format("unknown scenario '{}' (known: {})", name, fmt::join(ScenarioNames(), ", ")));
}

}  // namespace sratrl::env
