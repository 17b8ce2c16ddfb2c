// `sratrl scenario list|show|check`: the registered scenarios and their configs as text.
#include <fmt/format.h>

#include <algorithm>

#include "commands.h"
#include "sratrl/core/atomic_file.h"
#include "sratrl/env/highway_env.h"
#include "sratrl/env/registry.h"
#include "sratrl/env/task_measure.h"

namespace sratrl::cli {
namespace {

void PrintStats(const env::EnvConfig& c, int resets) {
  const env::TrafficStats s = env::MeasureInitialTraffic(c, resets);
  fmt::print("scenario={} density={} resets={}\n", c.scenario, c.density, resets);
  fmt::print("vehicles={:.1f} per_km_per_lane={:.1f} mean_same_lane_gap_m={:.1f}\n", s.vehicles, s.per_km_lane,
             s.mean_gap);
}

}  // namespace

Command AddScenario(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("scenario", "list scenarios, print or check a config");
  cmd->require_subcommand(1);
  CLI::App* list = cmd->add_subcommand("list", "registered scenarios");
  CLI::App* show = cmd->add_subcommand("show", "print a scenario's full config as TOML, each key with the values it accepts");
  auto env = std::make_shared<EnvOptions>();
  env->Register(show, "lanechange");
  CLI::App* stats = cmd->add_subcommand("stats", "initial traffic statistics over many resets");
  auto stats_env = std::make_shared<EnvOptions>();
  stats_env->Register(stats, "lanechange");
  auto resets = std::make_shared<int>(100);
  stats->add_option("--resets", *resets, "resets to average over")->check(Range(1, 100000));
  CLI::App* check = cmd->add_subcommand("check", "parse and validate a TOML config file, print it resolved");
  auto file = std::make_shared<std::string>();
  check->add_option("file", *file, "config file")->required();
  return {cmd, [=] {
            if (list->parsed()) {
              for (const auto& s : env::Scenarios()) fmt::print("{:<16} {}\n", s.name, s.description);
              for (const char* f : {"merge-v0", "roundabout-v0", "intersection-v0"}) {
                fmt::print("{:<16} highway-env's {} with its default config, bit for bit (network simulator; "
                           "rollout, bench sim, compare-highway-env, Python)\n", f, f);
              }
            } else if (show->parsed()) {
              fmt::print("{}", env::ToToml(env->Resolve(), /*ranges=*/true));
            } else if (stats->parsed()) {
              PrintStats(stats_env->Resolve(), *resets);
            } else if (check->parsed()) {
              fmt::print("{}", env::ToToml(env::ParseEnvConfig(ReadFile(*file), *file)));
            }
            return 0;
          }};
}

}  // namespace sratrl::cli
