// `sratrl compare-highway-env`: replays highway-env reference files and reports the largest differences.
#include <fmt/format.h>

#include "commands.h"
#include "sratrl/core/atomic_file.h"
#include "sratrl/core/check.h"
#include "sratrl/env/episode_json.h"
#include "sratrl/env/family/family_reference.h"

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
  int bad_files = 0;
  for (const std::string& file : o.files) {
    // A bad file is reported with its name and the others are still compared; the exit status says so.
    env::CaseComparison runs[2];
    try {
      const std::string text = ReadFile(file);
      if (env::family::IsFamilyReference(text)) {  // merge-v0, roundabout-v0, intersection-v0 (glibc math only)
        runs[0] = env::family::CompareFamilyCase(text, false);
        runs[1] = env::family::CompareFamilyCase(text, true);
      } else {
        runs[0] = env::CompareHighwayEnvCase(text, false, o.math);
        runs[1] = env::CompareHighwayEnvCase(text, true, o.math);
      }
    } catch (const InputError& e) {
      fmt::print(stderr, "error: {}: {}\n", file, e.what());
      ++bad_files;
      continue;
    }
    for (const env::CaseComparison& c : runs) {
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
  if (bad_files > 0) {
    // The documented last line must not read as a match when a file was not compared.
    fmt::print(stderr, "error: {} of {} files could not be compared\n", bad_files, o.files.size());
    fmt::print("max_abs_diff=nan\n");
    return 2;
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
  cmd->add_option("--tolerance", o->tolerance, "largest accepted absolute difference, in [0, 1]")
      ->check(Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_flag("--verbose", o->verbose, "print every field, not only those above the tolerance");
  return {cmd, [o] { return Run(*o); }};
}

}  // namespace sratrl::cli
