// sratrl: highway simulator, safe transfer RL and the paper's experiments behind one command line.
#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <iostream>

#include "commands.h"
#include "sratrl/core/atomic_file.h"
#include "sratrl/core/check.h"
#include "sratrl/env/registry.h"

namespace sratrl::cli {

void EnvOptions::Register(CLI::App* cmd, const std::string& default_scenario) {
  scenario = default_scenario;
  scenario_option =
      cmd->add_option("--scenario", scenario, "registered scenario (see `sratrl scenario list`)")->capture_default_str();
  cmd->add_option("--config", config_file, "TOML env config file (overrides the scenario preset)");
  cmd->add_option("--density", density, "traffic density preset: low, medium or high (custom: keep the spacing_ds / spacing_zeta given)");
  cmd->add_option("--set", overrides, "override one config key: --set key=value (repeatable)");
}

env::EnvConfig EnvOptions::Resolve() const {
  env::EnvConfig c;
  if (config_file.empty()) {
    c = env::ScenarioDefaults(scenario);
  } else {
    if (std::filesystem::is_directory(config_file)) {
      throw InputError(fmt::format("--config '{}' is a folder, not a TOML file", config_file));
    }
    // A file without `scenario` applies to --scenario's preset; a file naming another one than a given
    // --scenario is a contradiction, not a silent choice.
    c = env::ParseEnvConfig(ReadFile(config_file), config_file, scenario);
    if (scenario_option != nullptr && scenario_option->count() > 0 && c.scenario != scenario) {
      throw InputError(fmt::format("--config '{}' is for scenario '{}', --scenario says '{}'", config_file, c.scenario,
                                   scenario));
    }
  }
  for (const auto& kv : overrides) {
    if (!density.empty() && kv.rfind("density=", 0) == 0) {
      throw InputError(fmt::format("--density {} and --set {}: give the density once", density, kv));
    }
  }
  if (!density.empty()) env::ApplyDensityPreset(&c, density);
  for (const auto& kv : overrides) env::ApplyOverride(&c, kv);
  env::Validate(c);
  return c;
}

namespace {
std::vector<std::string>& Arguments() {
  static std::vector<std::string> args;
  return args;
}
}  // namespace

const std::vector<std::string>& CommandLine() { return Arguments(); }
void SetCommandLine(int argc, char** argv) { Arguments().assign(argv + 1, argv + argc); }

CLI::Validator NotNan() {
  return CLI::Validator(
      [](std::string& in) -> std::string {
        double v = 0;
        if (CLI::detail::lexical_cast(in, v) && std::isnan(v)) return "NaN is not a value";
        if (in.find_first_of("xX") != std::string::npos) {
          return fmt::format("'{}' is a hexadecimal number: write it in decimal", in);
        }
        return {};
      },
      "");
}

// CLI11 2.1 converts integers with strtoll's base 0, so "0700" is octal 448 and "010" is 8: refused.
std::string LeadingZero(const std::string& in) {
  if (in.size() < 2 || in[0] != '0') return {};
  const std::size_t first = in.find_first_not_of('0');
  return fmt::format("'{}' has a leading zero (it would be read as octal): write {}", in,
                     first == std::string::npos ? "0" : in.substr(first));
}

CLI::Validator WholeNumber() {
  return CLI::Validator(
      [](std::string& in) -> std::string {
        if (!in.empty() && std::all_of(in.begin(), in.end(), [](char c) { return c >= '0' && c <= '9'; })) {
          return LeadingZero(in);
        }
        std::string hint;
        double v = 0;
        if (CLI::detail::lexical_cast(in, v) && std::isfinite(v) && v >= 0 && v == std::floor(v) && v < 1e15 &&
            in.find_first_of("eE") != std::string::npos) {
          hint = fmt::format("{:.0f}", v);
        }
        return hint.empty() ? fmt::format("'{}' is not a whole number of decimal digits (0, 1, 2, ...)", in)
                            : fmt::format("'{}' is not a whole number of decimal digits: write {}", in, hint);
      },
      "");
}

void CheckOptionValues(CLI::App* app) {
  // An empty value given on purpose (`--density ""`) was read as "not given"; no option of ours means anything by it.
  const CLI::Validator not_empty([](std::string& in) -> std::string { return in.empty() ? "an empty value" : ""; }, "");
  for (CLI::Option* o : app->get_options()) {
    const std::string type = o->get_type_name();
    if (type == "INT" || type == "UINT") o->check(WholeNumber());
    if (type == "FLOAT") o->check(NotNan());
    if (o->get_expected_min() > 0) o->check(not_empty);
  }
  for (CLI::App* sub : app->get_subcommands({})) CheckOptionValues(sub);
}

CLI::Validator SeedValue() {
  return CLI::Validator(
      [](std::string& in) -> std::string {
        std::uint64_t v = 0;
        const auto [end, ec] = std::from_chars(in.data(), in.data() + in.size(), v);
        if (in.empty() || ec != std::errc() || end != in.data() + in.size()) {
          return "'" + in + "' is not a seed (a whole number from 0 to 2^64 - 1)";
        }
        return LeadingZero(in);
      },
      "SEED");
}

namespace {

// The option `name` of the subcommand that was parsed (searching down from `app`), or null.
const CLI::Option* ParsedOption(const CLI::App* app, const std::string& name) {
  for (const CLI::App* sub : app->get_subcommands({})) {
    if (!sub->parsed()) continue;
    if (const CLI::Option* o = ParsedOption(sub, name)) return o;
    if (const CLI::Option* o = sub->get_option_no_throw(name)) return o;
  }
  return nullptr;
}

}  // namespace

void RefuseEmptyListItems(const CLI::App& app, int argc, char** argv) {
  // CLI11 drops the empty items of a comma-separated value, so `--caution 1,,2` was read as 1,2.
  for (int i = 1; i < argc; ++i) {
    const std::string t = argv[i];
    if (t.rfind("--", 0) != 0) continue;
    const std::size_t eq = t.find('=');
    const std::string name = t.substr(0, eq);
    const CLI::Option* o = ParsedOption(&app, name);
    if (o == nullptr || o->get_delimiter() != ',') continue;
    const std::string value = eq != std::string::npos ? t.substr(eq + 1) : (i + 1 < argc ? argv[i + 1] : "");
    if (value.find(",,") != std::string::npos || (value.size() > 1 && (value.front() == ',' || value.back() == ','))) {
      throw InputError(fmt::format("{} {}: an empty item in the comma-separated list", name, value));
    }
  }
}

}  // namespace sratrl::cli

int main(int argc, char** argv) {
  CLI::App app{"sratrl: highway-env-compatible simulator and safety-regulated transfer RL (SRATRL)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("sratrl ") + SRATRL_VERSION);
  std::vector<sratrl::cli::Command> commands = {
      sratrl::cli::AddRollout(app),   sratrl::cli::AddCalibrate(app), sratrl::cli::AddCompare(app),
      sratrl::cli::AddBench(app),     sratrl::cli::AddScenario(app),  sratrl::cli::AddReproduce(app),
      sratrl::cli::AddReport(app),    sratrl::cli::AddRender(app),    sratrl::cli::AddView(app),
      sratrl::cli::AddSnapshots(app)};
#ifdef SRATRL_WITH_TORCH
  commands.push_back(sratrl::cli::AddTrain(app));
  commands.push_back(sratrl::cli::AddEval(app));
  commands.push_back(sratrl::cli::AddExport(app));
  commands.push_back(sratrl::cli::AddBound(app));
#endif
  sratrl::cli::CheckOptionValues(&app);
  sratrl::cli::SetCommandLine(argc, argv);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    sratrl::cli::RefuseEmptyListItems(app, argc, argv);
    for (const auto& c : commands) {
      if (c.app->parsed()) return c.run();
    }
    return 1;
  } catch (const sratrl::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const sratrl::DivergedError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 4;
  } catch (const std::exception& e) {
    std::cerr << "internal error: " << e.what() << "\n";
    return 3;
  }
}
