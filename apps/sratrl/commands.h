// Subcommands of the `sratrl` CLI; each registers its options on the app and returns its handler.
#pragma once

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <functional>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <type_traits>
#include <vector>

#include "sratrl/core/check.h"
#include "sratrl/env/config.h"
#include "sratrl/env/episode_json.h"

namespace sratrl {
struct Interval;
}

namespace sratrl::cli {

/// A 95 % interval as the JSON of eval and bound files: {mean, lo, hi, n}.
[[nodiscard]] nlohmann::json IntervalJson(const Interval& i);

using Handler = std::function<int()>;

/// A registered subcommand and what runs when it is chosen.
struct Command {
  CLI::App* app;
  Handler run;
};

/// The program's arguments (without the program), as main received them.
[[nodiscard]] const std::vector<std::string>& CommandLine();
void SetCommandLine(int argc, char** argv);

/// --scenario, --config FILE, --density, --set key=value (repeatable): the env config of a command.
struct EnvOptions {
  std::string scenario = "lanechange";
  std::string config_file;
  std::string density;
  std::vector<std::string> overrides;
  CLI::Option* scenario_option = nullptr;  // to tell a given --scenario from the default
  void Register(CLI::App* cmd, const std::string& default_scenario);
  [[nodiscard]] env::EnvConfig Resolve() const;
};

/// Episode recordings named by their --label (default: each file's stem); InputError when the counts differ.
[[nodiscard]] std::vector<std::pair<std::string, env::RecordedEpisode>> LoadLabelledEpisodes(
    const std::vector<std::string>& files, const std::vector<std::string>& labels);

/// Refuses NaN (CLI11's Range lets it through: every comparison with NaN is false) and hexadecimal floats.
[[nodiscard]] CLI::Validator NotNan();
/// Decimal digits only: CLI11 2.1 reads integers with strtoll's base 0 and leading blanks, so "0x10" was 16 and
/// " 5" was 5, while "1e3" got a range message; a leading zero ("0700", octal 448) is refused too. No integer flag
/// takes a negative value.
[[nodiscard]] CLI::Validator WholeNumber();
/// CLI::Range that also refuses NaN; the bounds' type is the option's (integer bounds print as integers, and an
/// integer range first asks for a whole number, reporting only the first failure).
template <typename T>
[[nodiscard]] CLI::Validator Range(T lo, T hi) {
  if constexpr (std::is_integral_v<T>) {
    const CLI::Validator whole = WholeNumber(), range = CLI::Range(lo, hi);
    return CLI::Validator(
        [whole, range](std::string& in) {
          std::string e = whole(in);
          return e.empty() ? range(in) : e;
        },
        range.get_description());
  } else {
    return CLI::Range(lo, hi) & NotNan();
  }
}
/// Gives every option of `app` and its subcommands the checks all of them share (added where parsing starts, so no
/// option is forgotten): integers are WholeNumbers, no number is NaN, no value
/// is empty.
void CheckOptionValues(CLI::App* app);
/// A list option given a value twice (`--methods sratrl,sratrl` ran the job twice, `--seeds 0,0` evaluated one seed
/// twice as if two): refused naming the flag and the value.
template <typename T>
void RefuseDuplicates(const char* flag, const std::vector<T>& values) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (values[i] == values[j]) throw InputError(fmt::format("{}: {} is given twice", flag, values[i]));
    }
  }
}
/// Refuses an empty item in a comma-separated option value (`--caution 1,,2`: CLI11 drops it silently).
void RefuseEmptyListItems(const CLI::App& app, int argc, char** argv);
/// A seed: decimal digits that fit in 64 bits (CLI11 2.1 wraps "-1" and truncates "1e23" into unsigned options).
[[nodiscard]] CLI::Validator SeedValue();

/// A nested subcommand (e.g. `bench sac`).
using SubCommand = Command;

Command AddRollout(CLI::App& app);
Command AddCalibrate(CLI::App& app);
Command AddCompare(CLI::App& app);
Command AddBench(CLI::App& app);
Command AddScenario(CLI::App& app);
Command AddReproduce(CLI::App& app);
Command AddReport(CLI::App& app);
Command AddRender(CLI::App& app);
Command AddView(CLI::App& app);
Command AddSnapshots(CLI::App& app);
#ifdef SRATRL_WITH_TORCH
SubCommand AddBenchSac(CLI::App* bench);
Command AddTrain(CLI::App& app);
Command AddEval(CLI::App& app);
Command AddExport(CLI::App& app);
Command AddBound(CLI::App& app);
#endif

}  // namespace sratrl::cli
