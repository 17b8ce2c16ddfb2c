// The run files `report` reads (metrics.csv, train.json, timing.csv, eval JSON, eval_ngsim.csv, bound.json): the
// input is split at "\n@@\n" into those six files of one run directory, then ReadRuns and WriteReport's tables.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "harness.h"
#include "sratrl/experiments/report.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fs = std::filesystem;
  static const fs::path root = fs::temp_directory_path() / ("sratrl_fuzz_run_files_" + std::to_string(::getpid()));
  static const bool removed_at_exit = std::atexit([] {
    std::error_code ec;
    fs::remove_all(root, ec);
  }) == 0;
  (void)removed_at_exit;
  const fs::path run = root / "runs" / "sratrl_s0";
  fs::create_directories(run);
  const char* names[] = {"metrics.csv", "train.json", "timing.csv", "eval_lanechange_medium.json", "eval_ngsim.csv",
                         "bound.json"};
  const std::string text = sratrl::fuzz::Text(data, size);
  std::size_t at = 0;
  for (const char* name : names) {
    const std::size_t end = std::min(text.find("\n@@\n", at), text.size());
    std::ofstream(run / name, std::ios::binary) << text.substr(at, end - at);
    at = std::min(end + 4, text.size());
  }
  sratrl::fuzz::ExpectParsedOrInputError([&] {
    sratrl::experiments::ReportOptions o;  // no figures script: tables and report.md only
    (void)sratrl::experiments::WriteReport(root.string(), o);
  });
  return 0;
}
