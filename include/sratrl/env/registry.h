// Scenarios registered by name. Each is a preset of EnvConfig; a config file names one and overrides fields.
//
// | name            | road            | traffic                         | reward      | sim / policy | duration |
// |-----------------|-----------------|---------------------------------|-------------|--------------|----------|
// | highway-v0      | 4 x 4 m         | highway-env, 50 cars            | highway     | 15 / 1 Hz    | 40 s     |
// | highway-fast-v0 | 3 x 4 m         | highway-env, 20 cars, ego-only  | highway     | 5 / 1 Hz     | 30 s     |
// | lanechange      | 4 x 5 m         | density (medium), goal = right  | lanechange  | 10 / 1 Hz    | 30 s     |
// | lanechange-cal  | 4 x 5 m         | density (calibrated), goal      | lanechange  | 10 / 1 Hz    | 30 s     |
// | source          | 4 x 5 m         | density (sparse, short window)  | intrinsic   | 10 / 1 Hz    | 30 s     |
#pragma once

#include <string>
#include <vector>

#include "sratrl/env/config.h"

namespace sratrl::env {

/// A density label's spacing d = d_s + v / zeta (paper section VII.A); each scenario has its own table.
struct DensityPreset {
  std::string name;  // low | medium | high
  double spacing_ds = 0, spacing_zeta = 0;
};

struct ScenarioInfo {
  std::string name;
  std::string description;
  EnvConfig (*make)();
  std::vector<DensityPreset> densities;  // empty: the lanechange table
};

/// All registered scenarios, in registration order.
[[nodiscard]] const std::vector<ScenarioInfo>& Scenarios();

/// Names of the registered scenarios.
[[nodiscard]] std::vector<std::string> ScenarioNames();

/// The density table of a scenario (lanechange's for a scenario without one of its own, or an unknown name).
[[nodiscard]] const std::vector<DensityPreset>& ScenarioDensityPresets(const std::string& scenario);

/// The preset config of a scenario; throws InputError listing the known names for an unknown one.
[[nodiscard]] EnvConfig ScenarioDefaults(const std::string& name);

}  // namespace sratrl::env
