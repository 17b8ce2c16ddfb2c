// `sratrl compare-highway-env`: replays highway-env reference files and reports the largest differences.
#include <fmt/format.h>

#include "commands.h"
#include "sratrl/core/atomic_file.h"
#include "sratrl/env/episode_json.h"

namespace sratrl::cli {
namespace {

struct CompareOptions {
  std::vector<std::string> files;
  std::string math = "exact";
  double tolerance = 1e-9;
  bool verbose = false;
};

int Run(const CompareOptions& o) {
  double worst = 0;
  for (const std::string& file : o.files) {
    const std::string text = ReadFile(file);
    for (const bool from_seed : {false, true}) {
      const env::CaseComparison c = env::CompareHighwayEnvCase(text, from_seed, o.math);
      fmt::print("{} [from {}] max_abs_diff={:.3g}{}\n", file, c.mode, c.max_abs_diff,
                 c.max_abs_diff <= o.tolerance ? "" : "  FAIL");
      for (const auto& f : c.fields) {
        if (o.verbose || f.max_abs_diff > o.tolerance) {
          fmt::print("  {:<34} {:>10.3g}  ({} values){}\n", f.field, f.max_abs_diff, f.count,
                     f.max_abs_diff > 0 ? "  at " + f.where : "");
        }
      }
      worst = std::max(worst, c.max_abs_diff);
    }
  }
  fmt::print("max_abs_diff={:.17g}\n", worst);
  return worst <= o.tolerance ? 0 : 1;
}

}  // namespace

Command AddCompare(CLI::App& app) {
  auto o = std::make_shared<CompareOptions>();
  CLI::App* cmd = app.add_subcommand("compare-highway-env",
                                     "replay highway-env reference cases (from the recorded state and from the seed)");
  cmd->add_option("files", o->files, "reference case JSON files")->required()->check(CLI::ExistingFile);
  cmd->add_option("--math", o->math, "exact (glibc) or simd (SLEEF)")
      ->check(CLI::IsMember({"exact", "simd"}))
      ->capture_default_str();
  cmd->add_option("--tolerance", o->tolerance, "largest accepted absolute difference")->capture_default_str();
  cmd->add_flag("--verbose", o->verbose, "print every field, not only those above the tolerance");
  return {cmd, [o] { return Run(*o); }};
}

}  // namespace sratrl::cli
