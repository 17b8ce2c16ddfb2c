// Aggregation of a folder of finished runs into the paper's tables and the data of its figures (`sratrl report`):
// per method and density, the mean +- std over training seeds of each seed's evaluation means; training curves as
// mean +- std over seeds per epoch; training-time safety totals. Writes Markdown and CSV tables, curves.csv and
// report.md; figures come from scripts/figures.py (matplotlib) when it is available.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace sratrl::experiments {

/// One episode of `eval --ngsim` (a row of eval_ngsim.csv).
struct NgsimEpisode {
  std::string mode;  // "recording" | "continue"
  double ret = 0, cost = 0, velocity = 0, duration = 0, switches = 0;
  bool crashed = false, goal = false, by_replayed = false;
};

/// One run directory as the report sees it.
struct RunData {
  std::string name, variant, algo;
  std::string engine;  // train.json's "engine" (kUnrecordedEngine where absent); "" for a scripted driver
  std::uint64_t seed = 0;
  std::map<std::string, std::vector<double>> curves;  // metrics.csv columns (by header name)
  std::map<std::string, std::map<std::string, double>> eval;  // density -> metric -> mean over evaluation seeds
  std::map<std::string, std::string> eval_protocol;  // density -> its episodes, seeds and actions, in words
  double wall_s = 0;                                          // sum of timing.csv
  std::vector<NgsimEpisode> ngsim;                            // eval_ngsim.csv (Table III)
  std::string bound_json;                                     // bound.json (Theorem 1), "" when absent
};

/// Reads every run under dir/runs (InputError for a malformed file).
[[nodiscard]] std::vector<RunData> ReadRuns(const std::string& dir);

/// "" when every evaluation file of `runs` has one protocol (episodes per seed, seeds, actions); otherwise one
/// line naming each protocol with its files, since the tables' cells then average evaluations of different sizes.
[[nodiscard]] std::string MixedProtocolsLine(const std::vector<RunData>& runs);

struct Cell {
  double mean = 0, std = 0;
  int n = 0;  // seeds; 0 = no data
};

/// Mean and population std over the runs of `variant` of eval[density][metric].
[[nodiscard]] Cell EvalCell(const std::vector<RunData>& runs, const std::string& variant, const std::string& density,
                            const std::string& metric);
/// The same over the last value of a metrics.csv column.
[[nodiscard]] Cell FinalCell(const std::vector<RunData>& runs, const std::string& variant, const std::string& column);

struct ReportOptions {
  std::string figures_script;  // scripts/figures.py; empty or missing: figures are skipped (noted in report.md)
  std::string python = "python3";
  std::string command_line;  // what produced the runs, for report.md
};

/// Writes dir/report.md, dir/tables/*.{md,csv}, dir/figures/curves.csv (+ PNG/SVG); returns report.md's path.
std::string WriteReport(const std::string& dir, const ReportOptions& options);

}  // namespace sratrl::experiments
