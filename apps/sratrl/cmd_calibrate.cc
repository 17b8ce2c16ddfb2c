// `sratrl calibrate`: the frontier of a task without training. The expert (with the lane keeper that moves toward
// the goal) over a sweep of its caution, the weight of the THW cost in its plan, and the other scripted drivers,
// each on the same episodes: velocity, cost, crash ratio, reward, goal share and SRATRL's latch curve r(tau), as a
// table and as JSON (docs/scenarios.md).
#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "sratrl/core/atomic_file.h"
#include "sratrl/env/task_measure.h"
#include "sratrl/rl/guidance.h"

namespace sratrl::cli {
namespace {

struct CalibrateOptions {
  EnvOptions env;
  int episodes = 300;
  std::uint64_t seed = 5000000;  // away from the evaluation episodes (seed s * 1e6 + k for s = 0, 1, 2)
  std::vector<double> cautions = {1, 2, 4, 8, 16, 32, 64, 128};
  std::vector<std::string> drivers = {"idle", "random", "keep-right"};
  std::string json_out;
};

nlohmann::json Point(const std::string& driver, const double* caution, const std::vector<env::ScriptedEpisode>& eps) {
  double ret = 0, cost = 0, velocity = 0, crash = 0, goal = 0;
  std::vector<std::vector<double>> costs;
  for (const env::ScriptedEpisode& e : eps) {
    ret += e.ret, cost += e.cost, velocity += e.velocity, crash += e.crashed, goal += e.goal;
    costs.push_back(e.step_costs);
  }
  const double n = static_cast<double>(eps.size());
  nlohmann::json latch = nlohmann::json::array();
  for (const double tau : rl::kLatchTaus) latch.push_back(rl::LatchInterventionRate(costs, tau));
  return {{"driver", driver},         {"caution", caution ? nlohmann::json(*caution) : nlohmann::json(nullptr)},
          {"velocity", velocity / n}, {"cost", cost / n},
          {"crash", crash / n},       {"reward", ret / n},
          {"goal", goal / n},         {"latch", latch}};
}

int Run(const CalibrateOptions& o) {
  RefuseDuplicates("--caution", o.cautions);
  const env::EnvConfig config = o.env.Resolve();
  std::vector<std::uint64_t> seeds;
  for (int k = 0; k < o.episodes; ++k) seeds.push_back(o.seed + static_cast<std::uint64_t>(k));
  const env::TrafficStats traffic = env::MeasureInitialTraffic(config, 100);
  nlohmann::json doc = {{"scenario", config.scenario},
                        {"density", config.density},
                        {"episodes", o.episodes},
                        {"seed", o.seed},
                        {"taus", rl::kLatchTaus},
                        {"vehicles", traffic.vehicles},
                        {"vehicles_per_km_lane", traffic.per_km_lane},
                        {"config", env::ToToml(config)},
                        {"points", nlohmann::json::array()}};
  fmt::print("# scenario={} density={} episodes={} seed={} vehicles={:.1f} per_km_lane={:.1f}\n", config.scenario,
             config.density, o.episodes, o.seed, traffic.vehicles, traffic.per_km_lane);
  fmt::print("{:<11} {:>7} {:>8} {:>7} {:>6} {:>8} {:>6} {:>8} {:>8}\n", "driver", "caution", "velocity", "cost",
             "crash", "reward", "goal", "r(0)", "r(0.5)");
  auto add = [&](const std::string& driver, const double* caution, const env::ExpertConfig& expert) {
    const nlohmann::json p = Point(driver, caution, env::RunScriptedEpisodes(config, driver, expert, seeds));
    fmt::print("{:<11} {:>7} {:>8.2f} {:>7.3f} {:>6.3f} {:>8.2f} {:>6.3f} {:>8.4f} {:>8.4f}\n", driver,
               caution ? fmt::format("{:.2f}", *caution) : "-", p["velocity"].get<double>(), p["cost"].get<double>(),
               p["crash"].get<double>(), p["reward"].get<double>(), p["goal"].get<double>(),
               p["latch"][0].get<double>(), p["latch"][5].get<double>());
    std::fflush(stdout);
    doc["points"].push_back(p);
  };
  for (const double h : o.cautions) {
    env::ExpertConfig expert;
    expert.cost_weight = h;  // its caution: how many units of reward one unit of THW cost outweighs
    expert.follower_to_goal = true;
    add("expert", &h, expert);
  }
  for (const std::string& d : o.drivers) add(d, nullptr, {});
  if (!o.json_out.empty()) {
    WriteFileAtomic(o.json_out, doc.dump(2) + "\n");
    fmt::print("# wrote {}\n", o.json_out);
  }
  return 0;
}

}  // namespace

Command AddCalibrate(CLI::App& app) {
  auto o = std::make_shared<CalibrateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "calibrate", "the task's frontier without training: the expert over its caution, the other scripted drivers");
  o->env.Register(cmd, "lanechange-cal");
  cmd->add_option("--episodes", o->episodes, "episodes per driver (episode k uses env seed S + k)")
      ->check(Range(1, 1000000))
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "base env seed (default: away from the evaluation episodes)")
      ->check(SeedValue())
      ->capture_default_str();
  cmd->add_option("--caution", o->cautions,
                  "the expert's cost weights (units of reward per unit of THW cost), aggressive to cautious")
      ->check(Range(0.0, 1e6))
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--drivers", o->drivers, "the other scripted drivers")
      ->check(CLI::IsMember({"idle", "random", "keep-right"}))
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--json-out", o->json_out, "write every point as JSON (layout: docs/scenarios.md)");
  return {cmd, [o] { return Run(*o); }};
}

}  // namespace sratrl::cli
