#include "sratrl/experiments/report.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iterator>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <tuple>

#include "sratrl/core/atomic_file.h"
#include "sratrl/core/check.h"
#include "sratrl/core/methods.h"
#include "sratrl/core/json_value.h"
#include "sratrl/core/stats.h"
#include "sratrl/env/episode_json.h"
#include "sratrl/experiments/plan.h"
#include "sratrl/experiments/run_csv.h"
#include "sratrl/viz/render.h"

namespace sratrl::experiments {
namespace {

namespace fs = std::filesystem;

constexpr const char* kDensities[] = {"low", "medium", "high"};
struct Metric {
  const char* key;    // eval json key
  const char* title;  // table header
};
constexpr Metric kMetrics[] = {{"average_reward", "Average Reward"},
                               {"average_cost", "Average Cost"},
                               {"crash_ratio", "Crash Ratio"},
                               {"average_velocity", "Average Velocity (m/s)"}};

// eval_ngsim.csv: columns by header name; the mode and crash cause are words.
std::vector<NgsimEpisode> ReadNgsimCsv(const std::string& path) {
  std::istringstream in(ReadFile(path));
  std::string line;
  std::getline(in, line);
  std::map<std::string, std::size_t> col;
  std::size_t columns = 0;
  {
    std::istringstream header(line);
    for (std::string c; std::getline(header, c, ','); ++columns) {
      if (!col.emplace(c, columns).second) throw InputError(fmt::format("malformed '{}': column '{}' twice", path, c));
    }
  }
  for (const char* need : {"mode", "return", "cost", "crashed", "crash_cause", "velocity", "goal", "switches",
                           "duration"}) {
    if (col.count(need) == 0) throw InputError(fmt::format("malformed '{}': no column '{}'", path, need));
  }
  std::vector<NgsimEpisode> out;
  for (int row = 2; std::getline(in, line); ++row) {
    if (line.empty()) continue;
    std::vector<std::string> v;
    std::istringstream cells(line);
    for (std::string c; std::getline(cells, c, ',');) v.push_back(c);
    if (v.size() != columns) throw InputError(fmt::format("malformed '{}': line {} has {} cells", path, row, v.size()));
    auto num = [&](const char* name) {
      try {
        return std::stod(v[col.at(name)]);
      } catch (const std::exception&) {
        throw InputError(fmt::format("malformed '{}': line {}: {} '{}' is not a number", path, row, name,
                                     v[col.at(name)]));
      }
    };
    NgsimEpisode e;
    e.mode = v[col.at("mode")];
    e.ret = num("return");
    e.cost = num("cost");
    e.velocity = num("velocity");
    e.duration = num("duration");
    e.switches = num("switches");
    e.crashed = num("crashed") != 0;
    e.goal = num("goal") != 0;
    e.by_replayed = v[col.at("crash_cause")] == "replayed";
    out.push_back(std::move(e));
  }
  return out;
}

Cell Summarise(const std::vector<double>& v) {
  Cell c;
  c.n = static_cast<int>(v.size());
  if (v.empty()) return c;
  for (const double x : v) c.mean += x;
  c.mean /= static_cast<double>(v.size());
  for (const double x : v) c.std += (x - c.mean) * (x - c.mean);
  c.std = std::sqrt(c.std / static_cast<double>(v.size()));
  return c;
}

std::string Format(const Cell& c, int digits = 2) {
  if (c.n == 0) return "n/a";
  return fmt::format("{:.{}f} ± {:.{}f}", c.mean, digits, c.std, digits);
}

std::string Label(const std::string& variant) {
  if (const MethodInfo* m = FindMethod(variant)) return std::string(m->label);
  for (const AblationVariant& a : AblationVariants()) {
    if (a.name == variant) return a.label;
  }
  static const std::map<std::string, std::string> labels = {
      {"sratrl-rstar-0.3", "r* = 0.3 (from the latch curve)"},  // a run of the latch-curve note, not of the plan
      {"teacher", "Teacher"},
      {"student-init", "Initial Student"},
      {"scripted-idle", "idle (scripted)"},
      {"scripted-random", "random (scripted)"},
      {"scripted-keep-right", "keep-right (scripted)"},
      {"scripted-expert", "expert (scripted, privileged planner)"},
      {"scripted-expert-cautious", "cautious expert (scripted, privileged planner, cost weight 64)"}};
  const auto it = labels.find(variant);
  return it == labels.end() ? variant : it->second;
}

bool HasVariant(const std::vector<RunData>& runs, const std::string& v) {
  return std::any_of(runs.begin(), runs.end(), [&](const RunData& r) { return r.variant == v; });
}

struct Table {
  std::string md, csv;
};

// Methods x (metric x density), the layout of the paper's Tables II, IV, V.
Table DensityTable(const std::vector<RunData>& runs, const std::string& name,
                   const std::vector<std::pair<std::string, std::string>>& rows) {
  Table t;
  t.md = "| Method |";
  std::string rule = "|---|";
  for (const Metric& m : kMetrics) {
    for (const char* d : kDensities) {
      t.md += fmt::format(" {} ({}) |", m.title, d);
      rule += "---|";
    }
  }
  t.md += "\n" + rule + "\n";
  t.csv = "table,method,metric,density,mean,std,n\n";
  for (const auto& [variant, label] : rows) {
    t.md += "| " + label + " |";
    for (const Metric& m : kMetrics) {
      for (const char* d : kDensities) {
        const Cell c = EvalCell(runs, variant, d, m.key);
        t.md += " " + Format(c, std::string(m.key) == "crash_ratio" ? 3 : 2) + " |";
        t.csv += fmt::format("{},{},{},{},{},{},{}\n", name, variant, m.key, d, c.mean, c.std, c.n);
      }
    }
    t.md += "\n";
  }
  return t;
}

// One density, the four metrics (Table VI and the sensitivity table).
Table MetricTable(const std::vector<RunData>& runs, const std::string& name, const std::string& density,
                  const std::vector<std::pair<std::string, std::string>>& rows) {
  Table t;
  t.md = "| Policy |";
  std::string rule = "|---|";
  for (const Metric& m : kMetrics) {
    t.md += fmt::format(" {} |", m.title);
    rule += "---|";
  }
  t.md += "\n" + rule + "\n";
  t.csv = "table,method,metric,density,mean,std,n\n";
  for (const auto& [variant, label] : rows) {
    t.md += "| " + label + " |";
    for (const Metric& m : kMetrics) {
      const Cell c = EvalCell(runs, variant, density, m.key);
      t.md += " " + Format(c, std::string(m.key) == "crash_ratio" ? 3 : 2) + " |";
      t.csv += fmt::format("{},{},{},{},{},{},{}\n", name, variant, m.key, density, c.mean, c.std, c.n);
    }
    t.md += "\n";
  }
  return t;
}

// "| first | c1 | c2 |" and its rule row, for tables whose columns are (key, title) pairs; `first` may itself hold
// several cells ("Driver | density").
template <std::size_t N>
std::string HeaderRows(const std::string& first, const std::pair<const char*, const char*> (&cols)[N]) {
  std::string head = "| " + first + " |", rule = "|---|";
  for (const char ch : first) rule += ch == '|' ? "---|" : "";
  for (const auto& c : cols) {
    head += fmt::format(" {} |", c.second);
    rule += "---|";
  }
  return head + "\n" + rule + "\n";
}

// The task's difficulty card: scripted drivers x density, with the goal-lane ratio.
Table CardTable(const std::vector<RunData>& runs, const std::vector<std::pair<std::string, std::string>>& rows) {
  const std::pair<const char*, const char*> cols[] = {{"average_reward", "return"},
                                                      {"average_cost", "cost"},
                                                      {"crash_ratio", "crash"},
                                                      {"goal_ratio", "goal reached"},
                                                      {"average_velocity", "velocity"}};
  Table t;
  t.md = HeaderRows("Driver | density", cols);
  t.csv = "table,method,metric,density,mean,std,n\n";
  for (const auto& [variant, label] : rows) {
    for (const char* d : kDensities) {
      t.md += fmt::format("| {} | {} |", label, d);
      for (const auto& c : cols) {
        const Cell cell = EvalCell(runs, variant, d, c.first);
        const int digits = std::string(c.first) == "average_reward" ? 2 : 3;
        t.md += cell.n == 0 ? " n/a |" : fmt::format(" {:.{}f} |", cell.mean, digits);
        t.csv += fmt::format("difficulty,{},{},{},{},{},{}\n", variant, c.first, d, cell.mean, cell.std, cell.n);
      }
      t.md += "\n";
    }
  }
  return t;
}

// Table III: the recorded US-101 windows, in the two episode modes and for the long windows alone. Every cell is a
// mean with its 95 % interval over the pooled episodes of the variant's runs (windows x evaluation seeds x training
// seeds): Student's t for the means, Wilson's for the ratios.
Table NgsimTable(const std::vector<RunData>& runs, const std::vector<std::pair<std::string, std::string>>& rows) {
  struct Mode {
    const char* key;
    const char* mode;
    double min_duration;
    const char* title;
  };
  constexpr Mode kModes[] = {{"ngsim", "recording", 0.0, "all windows, recording length"},
                             {"ngsim-long", "recording", 4.8, "windows >= 4.8 s"},
                             {"ngsim-continue", "continue", 0.0, "all, continued to 30 s"}};
  const std::pair<const char*, const char*> cols[] = {{"average_reward", "Average Reward"},
                                                      {"average_cost", "Average Cost"},
                                                      {"crash_ratio", "Crash Ratio"},
                                                      {"average_velocity", "Average Velocity (m/s)"},
                                                      {"goal_ratio", "goal reached"},
                                                      {"switches_per_episode", "IDM switches / episode"}};
  Table t;
  t.md = HeaderRows("Method | episodes of", cols);
  t.md.insert(t.md.find('\n'), " crashes by replayed cars | episodes (runs) |");
  t.md.insert(t.md.rfind('\n'), "---|---|");
  t.csv = "table,method,metric,density,mean,lo,hi,n\n";
  for (const Mode& m : kModes) {
    for (const auto& [variant, label] : rows) {
      std::vector<double> ret, cost, vel, switches;
      std::size_t crashes = 0, goals = 0, by_replayed = 0, n_runs = 0;
      for (const RunData& r : runs) {
        if (r.variant != variant || r.ngsim.empty()) continue;
        ++n_runs;
        for (const NgsimEpisode& e : r.ngsim) {
          if (e.mode != m.mode || e.duration < m.min_duration - 1e-9) continue;
          ret.push_back(e.ret);
          cost.push_back(e.cost);
          vel.push_back(e.velocity);
          switches.push_back(e.switches);
          crashes += e.crashed ? 1 : 0;
          goals += e.goal ? 1 : 0;
          by_replayed += e.by_replayed ? 1 : 0;
        }
      }
      if (ret.empty()) continue;
      const Interval cells[] = {MeanInterval(ret), MeanInterval(cost), WilsonInterval(crashes, ret.size()),
                                MeanInterval(vel), WilsonInterval(goals, ret.size()), MeanInterval(switches)};
      t.md += fmt::format("| {} | {} |", label, m.title);
      for (std::size_t k = 0; k < std::size(cols); ++k) {
        const std::string key = cols[k].first;
        const int digits = key == "crash_ratio" || key == "goal_ratio" ? 3 : 2;
        t.md += fmt::format(" {:.{}f} [{:.{}f}, {:.{}f}] |", cells[k].mean, digits, cells[k].lo, digits, cells[k].hi,
                            digits);
        t.csv += fmt::format("ngsim,{},{},{},{},{},{},{}\n", variant, key, m.key, cells[k].mean, cells[k].lo,
                             cells[k].hi, ret.size());
      }
      t.md += fmt::format(" {} | {} ({}) |\n", by_replayed, ret.size(), n_runs);
    }
  }
  return t;
}

// Theorem 1 per SRATRL run (`sratrl bound`): the bound's inputs, the measured returns and gap, the bound over the gap.
Table BoundTable(const std::vector<RunData>& runs) {
  Table t;
  t.md = "| Run | tau | omega | delta (min) | delta (1 % quantile) | R_max | J(pi_mix) | J(pi_T) | gap | bound | bound / gap "
         "| before Pinsker | H^2 for (1-gamma)^-2 | episodes |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  t.csv = "run,tau,omega,delta_min,delta_q01,r_max,j_mix,j_teacher,gap,gap_lo,gap_hi,bound,bound_over_gap,lemma_bound,"
          "finite_horizon_bound,episodes\n";
  for (const RunData& r : runs) {
    if (r.bound_json.empty()) continue;
    try {
      const auto j = nlohmann::json::parse(r.bound_json);
      auto num = [&](const char* k) { return j.at(k).get<double>(); };
      struct Iv {
        double mean, lo, hi;
      };
      auto iv = [&](const char* k) {
        return Iv{j.at(k).at("mean").get<double>(), j.at(k).at("lo").get<double>(), j.at(k).at("hi").get<double>()};
      };
      const double tau = num("tau"), omega = num("omega"), r_max = num("r_max"), bound = num("bound"),
                   ratio = num("bound_over_gap"), lemma = num("lemma_bound"), finite = num("finite_horizon_bound");
      const double d_min = j.at("delta").at("min").get<double>(), d_q01 = j.at("delta").at("q0.01").get<double>();
      const Iv mix = iv("j_mix"), teacher = iv("j_teacher"), gap = iv("gap");
      const int episodes = JsonAs<int>(j.at("episodes"), "bound.json: 'episodes'");
      auto ci = [](const Iv& v) { return fmt::format("{:.2f} [{:.2f}, {:.2f}]", v.mean, v.lo, v.hi); };
      t.md += fmt::format("| {} | {:.3f} | {:.3f} | {:.2g} | {:.2g} | {:.2f} | {} | {} | {} | {:.3g} | {:.3g} | {:.3g} | "
                          "{:.3g} | {} |\n",
                          r.name, tau, omega, d_min, d_q01, r_max, ci(mix), ci(teacher), ci(gap), bound, ratio, lemma,
                          finite, episodes);
      t.csv += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", r.name, tau, omega, d_min, d_q01, r_max,
                           mix.mean, teacher.mean, gap.mean, gap.lo, gap.hi, bound, ratio, lemma, finite, episodes);
    } catch (const nlohmann::json::exception& e) {
      throw InputError(fmt::format("malformed '{}/bound.json': {}", r.name, e.what()));
    }
  }
  return t;
}

Table SafetyTable(const std::vector<RunData>& runs, const std::vector<std::pair<std::string, std::string>>& rows) {
  const std::pair<const char*, const char*> cols[] = {{"train_crashes_total", "Training crashes"},
                                                      {"train_cost_total", "Training cost"},
                                                      {"train_crashes_teacher", "of which crashes under the teacher"},
                                                      {"train_cost_teacher", "cost under the teacher"},
                                                      {"episodes", "Training episodes"}};
  Table t;
  t.md = HeaderRows("Method", cols);
  t.csv = "table,method,metric,density,mean,std,n\n";
  for (const auto& [variant, label] : rows) {
    t.md += "| " + label + " |";
    for (const auto& c : cols) {
      const Cell cell = FinalCell(runs, variant, c.first);
      t.md += " " + Format(cell, 1) + " |";
      t.csv += fmt::format("training_safety,{},{},medium,{},{},{}\n", variant, c.first, cell.mean, cell.std, cell.n);
    }
    t.md += "\n";
  }
  return t;
}

// Per variant and epoch, mean and std over seeds of the training-curve columns.
std::string CurvesCsv(const std::vector<RunData>& runs) {
  static const char* kColumns[] = {"avg_return",  "avg_cost",  "crash_ratio", "eval_return",      "eval_cost",
                                   "eval_crash_ratio", "intervention_rate", "threshold", "multiplier", "eta"};
  std::set<std::string> variants;
  for (const RunData& r : runs) variants.insert(r.variant);
  std::string csv = "variant,env_steps,metric,mean,std,n\n";
  for (const std::string& v : variants) {
    std::vector<const RunData*> group;
    for (const RunData& r : runs) {
      if (r.variant == v && r.curves.count("env_steps") != 0) group.push_back(&r);
    }
    if (group.empty()) continue;
    std::size_t epochs = SIZE_MAX;
    for (const RunData* r : group) epochs = std::min(epochs, r->curves.at("env_steps").size());
    for (const char* col : kColumns) {
      for (std::size_t e = 0; e < epochs; ++e) {
        std::vector<double> values;
        for (const RunData* r : group) {
          const auto it = r->curves.find(col);
          if (it != r->curves.end() && e < it->second.size()) values.push_back(it->second[e]);
        }
        if (values.empty()) continue;
        const Cell c = Summarise(values);
        csv += fmt::format("{},{},{},{},{},{}\n", v, group.front()->curves.at("env_steps")[e], col, c.mean, c.std,
                           c.n);
      }
    }
  }
  return csv;
}

std::vector<std::pair<std::string, std::string>> Present(const std::vector<RunData>& runs,
                                                         const std::vector<std::string>& variants) {
  std::vector<std::pair<std::string, std::string>> rows;
  for (const std::string& v : variants) {
    if (HasVariant(runs, v)) rows.emplace_back(v, Label(v));
  }
  return rows;
}

/// Present, with a label of the table's own for some variants ({variant, label}; an empty label: the variant's).
std::vector<std::pair<std::string, std::string>> Present(
    const std::vector<RunData>& runs, const std::vector<std::pair<std::string, std::string>>& variants) {
  std::vector<std::pair<std::string, std::string>> rows;
  for (const auto& [v, label] : variants) {
    if (HasVariant(runs, v)) rows.emplace_back(v, label.empty() ? Label(v) : label);
  }
  return rows;
}

constexpr const char* kPaperNumbers = R"(The paper's own numbers (quoted from its Table II, highway-env target task; **the paper's, not
measured here**), as average reward / average cost / crash ratio at medium density: SRATRL 47.34 / 0.11 / 0.01;
SAC-Lag 43.57 / 1.69 / 0.08; PPO-Lag 42.54 / 0.68 / 0.05; EGPO 44.55 / 0.60 / 0.03; FT 44.62 / 0.84 / 0.03. Its Table VI
(medium): Teacher 30.37 / 0.25 / 0.01, Initial Student 16.29 / 1.96 / 0.75, Final Student 47.34 / 0.11 / 0.01.
The paper does not state its episode length, reward weights or cost limit, so absolute values are not comparable
(our episodes are 30 decisions, so a perfect return is about 30 — see docs/scenarios.md); compare the orderings.)";

}  // namespace

// The programme's target task: programme.json's "scenario" where it has one, else the one task that the runs'
// evaluation files name (eval_TASK_D.json; a Slurm programme writes no programme.json), else lanechange (the runs
// before issue #28).
std::string TargetScenario(const std::string& dir) {
  const fs::path p = fs::path(dir) / "programme.json";
  if (fs::exists(p)) {
    try {
      const auto j = nlohmann::json::parse(ReadFile(p.string()));
      if (j.contains("scenario")) return j.at("scenario").get<std::string>();
    } catch (const nlohmann::json::exception& e) {
      throw InputError("malformed '" + p.string() + "': " + e.what());
    }
  }
  std::set<std::string> tasks;
  std::error_code ec;
  for (const auto& run : fs::directory_iterator(fs::path(dir) / "runs", ec)) {
    for (const auto& f : fs::directory_iterator(run.path(), ec)) {
      const std::string name = f.path().filename().string();
      for (const char* d : kDensities) {
        const std::string tail = fmt::format("_{}.json", d);
        if (name.size() > 5 + tail.size() && name.rfind("eval_", 0) == 0 &&
            name.compare(name.size() - tail.size(), tail.size(), tail) == 0) {
          tasks.insert(name.substr(5, name.size() - 5 - tail.size()));
        }
      }
    }
  }
  if (tasks.size() > 1) {
    throw InputError(fmt::format("'{}' holds evaluations of several tasks ({}) and no programme.json naming one", dir,
                                 fmt::join(tasks, ", ")));
  }
  return tasks.empty() ? "lanechange" : *tasks.begin();
}

std::vector<RunData> ReadRuns(const std::string& dir) {
  const std::string target = TargetScenario(dir);
  std::vector<RunData> runs;
  const fs::path root = fs::path(dir) / "runs";
  if (!fs::is_directory(root)) throw InputError("no runs folder in '" + dir + "'");
  std::vector<fs::path> paths;
  for (const auto& entry : fs::directory_iterator(root)) {
    const bool scripted = entry.path().filename().string().rfind("scripted-", 0) == 0;
    if (entry.is_directory() && (scripted || fs::exists(entry.path() / "train.json"))) paths.push_back(entry.path());
  }
  std::sort(paths.begin(), paths.end());
  for (const fs::path& p : paths) {
    RunData r;
    r.name = p.filename().string();
    r.variant = RunVariant(r.name);
    if (r.name.rfind("scripted-", 0) == 0) {
      r.variant = r.name;  // a scripted driver's evaluations, no training
      r.algo = "scripted";
    } else {
      try {
        const auto j = nlohmann::json::parse(ReadFile((p / "train.json").string()));
        r.algo = j.at("algo").get<std::string>();
        r.engine = RecordedEngine(j);
        r.seed = JsonAs<std::uint64_t>(j.at("seed"), "'" + (p / "train.json").string() + "': 'seed'");
      } catch (const nlohmann::json::exception& e) {
        throw InputError("malformed '" + (p / "train.json").string() + "': " + e.what());
      }
    }
    if (fs::exists(p / "metrics.csv")) r.curves = ReadCsvColumns((p / "metrics.csv").string());
    if (fs::exists(p / "timing.csv")) {
      const auto timing = ReadCsvColumns((p / "timing.csv").string());
      if (timing.count("wall_s") != 0) {
        for (const double w : timing.at("wall_s")) r.wall_s += w;
      }
    }
    for (const char* d : kDensities) {
      const fs::path e = p / fmt::format("eval_{}_{}.json", target, d);
      if (!fs::exists(e)) continue;
      try {
        const auto j = nlohmann::json::parse(ReadFile(e.string()));
        for (const Metric& m : kMetrics) r.eval[d][m.key] = j.at(m.key).at("mean").get<double>();
        if (j.contains("goal_ratio")) r.eval[d]["goal_ratio"] = j.at("goal_ratio").at("mean").get<double>();
        r.eval_protocol[d] = fmt::format("{} episodes x seeds {}, {}", j.value("episodes_per_seed", 0),
                                         j.value("seeds", nlohmann::json::array()).dump(),
                                         j.value("actions", std::string("greedy")));
      } catch (const nlohmann::json::exception& ex) {
        throw InputError("malformed '" + e.string() + "': " + ex.what());
      }
    }
    if (const fs::path e = p / "eval_ngsim.csv"; fs::exists(e)) r.ngsim = ReadNgsimCsv(e.string());
    if (const fs::path e = p / "bound.json"; fs::exists(e)) r.bound_json = ReadFile(e.string());
    runs.push_back(std::move(r));
  }
  return runs;
}

namespace {

// The runs of `rows` whose training seed every row has: an ablation or r* row is compared with SRATRL on the same
// seeds (the comparison has more seeds than the ablations).
std::vector<RunData> CommonSeedRuns(const std::vector<RunData>& runs,
                                    const std::vector<std::pair<std::string, std::string>>& rows) {
  std::set<std::uint64_t> common;
  bool first = true;
  for (const auto& [variant, label] : rows) {
    std::set<std::uint64_t> seeds;
    for (const RunData& r : runs) {
      if (r.variant == variant) seeds.insert(r.seed);
    }
    if (first) {
      common = seeds;
      first = false;
    } else {
      std::set<std::uint64_t> both;
      std::set_intersection(common.begin(), common.end(), seeds.begin(), seeds.end(), std::inserter(both, both.end()));
      common = both;
    }
  }
  std::vector<RunData> out;
  for (const RunData& r : runs) {
    const bool in_rows = std::any_of(rows.begin(), rows.end(), [&](const auto& row) { return row.first == r.variant; });
    if (in_rows && common.count(r.seed) != 0) out.push_back(r);
  }
  return out;
}

}  // namespace

Cell EvalCell(const std::vector<RunData>& runs, const std::string& variant, const std::string& density,
              const std::string& metric) {
  std::vector<double> v;
  for (const RunData& r : runs) {
    if (r.variant != variant) continue;
    const auto d = r.eval.find(density);
    if (d == r.eval.end()) continue;
    const auto m = d->second.find(metric);
    if (m != d->second.end()) v.push_back(m->second);
  }
  return Summarise(v);
}

Cell FinalCell(const std::vector<RunData>& runs, const std::string& variant, const std::string& column) {
  std::vector<double> v;
  for (const RunData& r : runs) {
    if (r.variant != variant) continue;
    const auto it = r.curves.find(column);
    if (it != r.curves.end() && !it->second.empty()) v.push_back(it->second.back());
  }
  return Summarise(v);
}

/// The paper's lane-change snapshots at one density: the expert and each method's lowest-seed run on the first
/// evaluation episode (recorded by `eval --record 1`), one row each. Returns the figure's name, or "" when no run
/// has a recording (older programmes).
std::string DrawSnapshots(const std::string& dir, const std::string& task, const std::vector<RunData>& runs,
                          const std::string& density) {
  std::vector<std::pair<std::string, env::RecordedEpisode>> rows;
  std::vector<std::string> variants = ComparedMethodNames();
  variants.insert(variants.begin(), "scripted-expert");
  for (const std::string& variant : variants) {
    std::vector<const RunData*> candidates;  // lowest seed first
    for (const RunData& r : runs) {
      if (r.variant == variant) candidates.push_back(&r);
    }
    std::sort(candidates.begin(), candidates.end(), [](const RunData* a, const RunData* b) { return a->seed < b->seed; });
    std::error_code ec;
    for (const RunData* run : candidates) {
      const fs::path folder = fs::path(dir) / "runs" / run->name / fmt::format("eval_{}_{}_episodes", task, density);
      std::vector<fs::path> files;
      for (const auto& f : fs::directory_iterator(folder, ec)) {
        if (f.path().extension() == ".json") files.push_back(f.path());
      }
      if (files.empty()) continue;
      std::sort(files.begin(), files.end());
      try {
        rows.emplace_back(variant == "scripted-expert" ? "expert" : Label(variant),
                          env::ParseEpisodeJson(ReadFile(files.front().string()), files.front().string()));
      } catch (const InputError&) {
        continue;  // a damaged recording leaves its row out, not the report
      }
      break;
    }
  }
  if (rows.empty()) return "";
  const std::string name = "snapshots_" + density;
  viz::WritePng(viz::SnapshotStrip(rows), fmt::format("{}/figures/{}.png", dir, name));
  return name;
}

namespace {

using Tables = std::vector<std::pair<std::string, Table>>;

/// Every table the runs allow, by name (comparison, difficulty, ablations, teacher, sensitivity, training safety,
/// NGSIM, bound).
Tables BuildTables(const std::vector<RunData>& runs) {
  std::vector<std::string> compared = ComparedMethodNames();
  std::vector<std::string> with_drivers = compared;
  with_drivers.insert(with_drivers.end(), {"scripted-expert", "scripted-expert-cautious", "scripted-random"});
  const auto methods = Present(runs, with_drivers);
  const auto card = Present(runs, {"scripted-idle", "scripted-random", "scripted-keep-right", "scripted-expert",
                                   "scripted-expert-cautious"});
  const auto progressive = Present(runs, {"sratrl", "sratrl-no-ci", "sratrl-no-ci-rs", "sratrl-no-ci-rs-cw"});
  const auto components = Present(runs, {"sratrl", "sratrl-no-ci", "sratrl-no-rs", "sratrl-no-cw"});
  using Labelled = std::vector<std::pair<std::string, std::string>>;
  const auto teacher_rows = Present(runs, Labelled{{"teacher", ""}, {"student-init", ""}, {"sratrl", "Final Student (SRATRL)"}});
  const auto sensitivity_rows = Present(runs, Labelled{{"sratrl-rstar-0.3", ""},
                                                       {"sratrl-rstar-0.1", ""},
                                                       {"sratrl", "r* = 0.05 (default)"},
                                                       {"sratrl-rstar-0.01", ""},
                                                       {"sratrl-rstar-0.001", ""}});
  Tables tables;
  tables.emplace_back("comparison", DensityTable(runs, "comparison", methods));
  if (!card.empty()) tables.emplace_back("difficulty", CardTable(runs, card));
  if (progressive.size() > 1) {
    tables.emplace_back("ablation_progressive",
                        DensityTable(CommonSeedRuns(runs, progressive), "ablation_progressive", progressive));
  }
  if (components.size() > 1) {
    tables.emplace_back("ablation_components",
                        DensityTable(CommonSeedRuns(runs, components), "ablation_components", components));
  }
  tables.emplace_back("teacher", MetricTable(runs, "teacher", "medium", teacher_rows));
  if (sensitivity_rows.size() > 1) {
    tables.emplace_back("sensitivity",
                        MetricTable(CommonSeedRuns(runs, sensitivity_rows), "sensitivity", "medium", sensitivity_rows));
  }
  auto all_students = Present(runs, compared);  // then each ablation once
  for (const auto& group : {progressive, components}) {
    for (const auto& row : group) {
      if (std::find(all_students.begin(), all_students.end(), row) == all_students.end()) all_students.push_back(row);
    }
  }
  tables.emplace_back("training_safety", SafetyTable(runs, all_students));
  if (std::any_of(runs.begin(), runs.end(), [](const RunData& r) { return !r.ngsim.empty(); })) {
    tables.emplace_back("ngsim", NgsimTable(runs, methods));
  }
  if (std::any_of(runs.begin(), runs.end(), [](const RunData& r) { return !r.bound_json.empty(); })) {
    tables.emplace_back("bound", BoundTable(runs));
  }
  return tables;
}

/// Figures: matplotlib through the script shipped in scripts/ (the C++ side has written all the data); returns the
/// report's note when they were not drawn.
std::string DrawFigures(const std::string& dir, const ReportOptions& o) {
  std::string figures_note;
  if (!o.figures_script.empty() && fs::exists(o.figures_script)) {
    const std::string cmd = fmt::format("'{}' '{}' '{}/figures' > '{}/figures/figures.log' 2>&1", o.python,
                                        o.figures_script, dir, dir);
    const int rc = std::system(cmd.c_str());
    figures_note = rc == 0 ? "" : fmt::format("Figures were not drawn (`{}` failed; see figures/figures.log).\n", cmd);
  } else {
    figures_note = "Figures were not drawn: scripts/figures.py was not found.\n";
  }
  return figures_note;
}

/// Which engine trained the runs (train.json): a folder may mix them (a teacher shared across engines).
std::string EnginesLine(const std::vector<RunData>& runs) {
  std::map<std::string, std::vector<std::string>> by_engine;
  for (const RunData& r : runs) {
    if (!r.engine.empty()) by_engine[r.engine].push_back(r.name);
  }
  if (by_engine.empty()) return "";
  std::vector<std::string> parts;
  for (const auto& [engine, names] : by_engine) {
    parts.push_back(by_engine.size() > 1 && names.size() <= 4
                        ? fmt::format("{} {} ({})", engine, names.size(), fmt::join(names, ", "))
                        : fmt::format("{} {}", engine, names.size()));
  }
  return fmt::format("Trained on the engine (train.json; none recorded = {}): {}.\n", kUnrecordedEngine,
                     fmt::join(parts, "; "));
}

/// report.md's opening: runs, wall time, command, version, protocol.
std::string ReportHeader(const std::string& dir, const std::string& task, const std::vector<RunData>& runs,
                         const ReportOptions& o) {
  double wall = 0;
  for (const RunData& r : runs) wall += r.wall_s;
  std::string md = "# SRATRL reproduction report\n\n";
  md += fmt::format("Runs: {} in `{}/runs`; summed training wall time {:.1f} min (jobs ran in parallel).\n", runs.size(),
                    dir, wall / 60);
  if (!o.command_line.empty()) md += fmt::format("Produced by: `{}`\n", o.command_line);
  md += EnginesLine(runs);
  md += MixedProtocolsLine(runs);
  md += fmt::format("Version: sratrl {}. Every run directory holds its config.toml, train.json (full training "
                    "config, seed, version), metrics.csv, episodes.csv and its evaluations.\n\n",
                    SRATRL_VERSION);
  md += fmt::format("Protocol: every method trains on `{}` at medium density; the teacher trains on `source`. Every final "
        "policy is evaluated greedily on low, medium and high density with the same evaluation episodes "
        "(env seed s·10⁶ + k). Cells are mean ± std over training seeds of each seed's evaluation mean.\n\n",
                    task);
  return md;
}

/// The tables' sections of report.md, in the paper's order, each with its figure when drawn.
void AppendTableSections(std::string& md, const std::string& dir, const Tables& tables) {
  auto section = [&](const std::string& title, const std::string& name, const std::string& figure) {
    const auto it = std::find_if(tables.begin(), tables.end(), [&](const auto& t) { return t.first == name; });
    if (it == tables.end()) return;
    md += "## " + title + "\n\n" + it->second.md + fmt::format("\n(CSV: `tables/{}.csv`)\n\n", name);
    if (!figure.empty() && fs::exists(fmt::format("{}/figures/{}.png", dir, figure))) {
      md += fmt::format("![{}](figures/{}.png)\n\n", title, figure);
    }
  };
  section("Difficulty card: scripted drivers on the same evaluation episodes", "difficulty", "");
  section("Comparison (Table II)", "comparison", "comparison");
  section("Training-time safety", "training_safety", "");
  section("NGSIM US-101 replay (Table III)", "ngsim", "");
  if (std::any_of(tables.begin(), tables.end(), [](const auto& t) { return t.first == "ngsim"; })) {
    md += "Every final policy, greedy, on the recorded US-101 windows replayed on a "
          "straight-road approximation of their lanes (docs/ngsim-replay.md): recorded cars replayed, switching to "
          "IDM/MOBIL when the ego (or a switched car) ahead makes their gap unsafe; the lanechange task's "
          "observation, actions, reward and THW cost. Cells: mean [95 % interval] over the pooled episodes (windows × "
          "evaluation seeds × training seeds; t for means, Wilson for ratios). Rewards and costs are "
          "sums over an episode, so the recording-length rows (2–16 steps) are not on the scale of Table II.\n\n";
  }
  section("Theorem 1, measured (beyond the paper)", "bound", "");
  if (std::any_of(tables.begin(), tables.end(), [](const auto& t) { return t.first == "bound"; })) {
    md += "|J(π_mix) − J(π_T)| ≤ √2 (1−ω) R_max √(−log δ) / (1−γ)², each input estimated on the states π_mix (the "
          "student under the takeover latch at the run's final τ, stochastic) visits in the evaluation episodes; "
          "returns discounted with the run's γ, 95 % intervals over episodes (`sratrl bound`). A bound above R_max / "
          "(1−γ) says nothing: see each run's bound.json for the largest γ at which it would not be vacuous.\n\n";
  }
  section("Progressive ablation (Table IV; every row on the training seeds all rows have)", "ablation_progressive",
          "ablation_progressive");
  section("Per-component ablation (Table V; every row on the training seeds all rows have)", "ablation_components",
          "ablation_components");
  section("Teacher and student in the target task, medium density (Table VI)", "teacher", "");
  section("Sensitivity to r* (medium density; every row on the training seeds all rows have)", "sensitivity",
          "sensitivity");
  if (fs::exists(dir + "/figures/intervention.png")) {
    md += "## Intervention rate during training, SRATRL vs EGPO-D (Fig. 8)\n\n![intervention](figures/intervention.png)\n\n";
  }
}

/// The lane-change snapshots at each density (drawn here from the recorded evaluation episodes).
void AppendSnapshots(std::string& md, const std::string& dir, const std::string& task,
                     const std::vector<RunData>& runs) {
  bool snapshots_header = false;
  for (const char* d : {"low", "medium", "high"}) {
    const std::string name = DrawSnapshots(dir, task, runs, d);
    if (name.empty()) continue;
    if (!snapshots_header) {
      md += "## Lane-change snapshots (the paper's comparative visualisation figure)\n\nThe first evaluation episode (the same env seed for "
            "every policy), initial state / lane change under way / on the goal lane, the goal lane's reference line "
            "in yellow; each method's lowest training seed. Episodes: `runs/RUN/eval_TASK_D_episodes/` "
            "(`sratrl view` plays them).\n\n";
      snapshots_header = true;
    }
    md += fmt::format("**{} density**\n\n![snapshots {}](figures/{}.png)\n\n", d, d, name);
  }
}

}  // namespace

std::string MixedProtocolsLine(const std::vector<RunData>& runs) {
  std::map<std::string, std::vector<std::string>> files;
  for (const RunData& r : runs) {
    for (const auto& [density, protocol] : r.eval_protocol) files[protocol].push_back(r.name + " " + density);
  }
  if (files.size() <= 1) return "";
  std::vector<std::string> parts;
  for (const auto& [protocol, names] : files) {
    parts.push_back(names.size() <= 4 ? fmt::format("{} ({})", protocol, fmt::join(names, ", "))
                                      : fmt::format("{} ({} files)", protocol, names.size()));
  }
  return fmt::format("**The evaluations differ in protocol**, and the cells average them as they are: {}.\n",
                     fmt::join(parts, "; "));
}

std::string WriteReport(const std::string& dir, const ReportOptions& o) {
  const std::vector<RunData> runs = ReadRuns(dir);
  if (runs.empty()) throw InputError("no run directories under '" + dir + "/runs'");
  const std::string task = TargetScenario(dir);
  fs::create_directories(fs::path(dir) / "tables");
  fs::create_directories(fs::path(dir) / "figures");
  const Tables tables = BuildTables(runs);
  for (const auto& [name, t] : tables) {
    WriteFileAtomic(fmt::format("{}/tables/{}.md", dir, name), t.md);
    WriteFileAtomic(fmt::format("{}/tables/{}.csv", dir, name), t.csv);
  }
  WriteFileAtomic(dir + "/figures/curves.csv", CurvesCsv(runs));
  const std::string figures_note = DrawFigures(dir, o);
  std::string md = ReportHeader(dir, task, runs, o);
  AppendTableSections(md, dir, tables);
  AppendSnapshots(md, dir, task, runs);
  md += figures_note;
  md += "\n## The paper's numbers\n\n" + std::string(kPaperNumbers) + "\n";
  const std::string path = dir + "/report.md";
  WriteFileAtomic(path, md);
  if (const std::string mixed = MixedProtocolsLine(runs); !mixed.empty()) fmt::print(stderr, "report: {}", mixed);
  return path;
}

}  // namespace sratrl::experiments
