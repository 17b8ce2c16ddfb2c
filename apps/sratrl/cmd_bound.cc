// `sratrl bound`: Theorem 1's return-deviation bound for an SRATRL run, its inputs and the measured gap.
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "sratrl/core/atomic_file.h"
#include "sratrl/core/check.h"
#include "sratrl/core/methods.h"
#include "sratrl/experiments/run_csv.h"
#include "sratrl/rl/bound.h"

namespace sratrl::cli {
namespace {

namespace fs = std::filesystem;

struct BoundCliOptions {
  std::string run, teacher, out;
  int episodes = 100;
  std::vector<std::uint64_t> seeds = {0};
  double tau = -1;  // < 0: the run's final threshold
};

// The run's final threshold: the last `threshold` cell of metrics.csv.
double FinalThreshold(const std::string& run) {
  const std::string path = run + "/metrics.csv";
  const std::optional<double> tau = experiments::LastValue(experiments::ReadCsvColumns(path), "threshold");
  if (!tau) throw InputError(fmt::format("'{}' has no threshold column (not an SRATRL run?): give --tau", path));
  return *tau;
}

// train.json's teacher path is relative to where the run was started (reproduce: its output folder).
std::string TeacherOf(const std::string& run) {
  const auto j = nlohmann::json::parse(ReadFile(run + "/train.json"), nullptr, false);
  if (j.is_discarded() || !j.contains("teacher") || !j["teacher"].is_string() || j["teacher"] == "") {
    throw InputError(fmt::format("'{}/train.json' names no teacher: give --teacher", run));
  }
  const std::string t = j["teacher"];
  for (const fs::path& p : {fs::path(t), fs::path(run) / ".." / ".." / t, fs::path(run) / ".." / fs::path(t).filename()}) {
    if (fs::exists(p / "checkpoint.pt")) return p.lexically_normal().string();
  }
  throw InputError(fmt::format("the teacher '{}' of '{}' was not found: give --teacher", t, run));
}

int RunBound(const BoundCliOptions& o) {
  RefuseDuplicates("--seeds", o.seeds);
  rl::FrozenPolicy student(o.run);
  const std::string teacher_dir = o.teacher.empty() ? TeacherOf(o.run) : o.teacher;
  rl::FrozenPolicy teacher(teacher_dir);
  const auto j_train = nlohmann::json::parse(ReadFile(o.run + "/train.json"), nullptr, false);
  rl::BoundOptions b;
  b.episodes = o.episodes;
  b.seeds = o.seeds;
  b.tau = o.tau >= 0 ? o.tau : FinalThreshold(o.run);
  if (j_train.is_discarded() || !j_train.contains("gamma") || !j_train["gamma"].is_number()) {
    throw InputError(fmt::format("'{}/train.json' has no numeric gamma", o.run));
  }
  b.gamma = j_train["gamma"].get<double>();
  // Theorem 1 is about SRATRL's latch mixture; for another method's run the mixture is hypothetical: said, and
  // recorded, rather than passed off as the run's own.
  const std::string algo = j_train.value("algo", "sratrl");
  const MethodInfo* method = FindMethod(algo);
  const bool hypothetical = method == nullptr || method->guidance != Guidance::kLatch;
  if (hypothetical) {
    fmt::print("# note: '{}' is a {} run, which never handed control to a teacher: this is the bound of the mixture it "
               "would make with '{}' at tau = {:.3f}, not of its training\n",
               o.run, algo, teacher_dir, b.tau);
  }
  const rl::BoundResult r = rl::MeasureBound(student, teacher, student.info().env, b);
  const double ratio = r.bound / std::max(std::abs(r.gap.mean), 1e-12);
  const nlohmann::json j = {{"run", o.run},
                            {"algo", algo},
                            {"hypothetical_mixture", hypothetical},
                            {"teacher", teacher_dir},
                            {"episodes", o.episodes * static_cast<int>(o.seeds.size())},
                            {"seeds", o.seeds},
                            {"tau", r.tau},
                            {"gamma", r.gamma},
                            {"r_max", r.r_max},
                            {"states", r.states},
                            {"teacher_share", r.teacher_share},
                            {"delta", {{"min", r.delta_min}, {"q0.001", r.delta_q001}, {"q0.01", r.delta_q01},
                                       {"q0.05", r.delta_q05}}},
                            {"omega", r.omega},
                            {"mean_l1", r.mean_l1},
                            {"j_mix", IntervalJson(r.j_mix)},
                            {"j_teacher", IntervalJson(r.j_teacher)},
                            {"j_student", IntervalJson(r.j_student)},
                            {"gap", IntervalJson(r.gap)},
                            {"bound", r.bound},
                            {"bound_delta_q0.01", r.bound_q01},
                            {"lemma_bound", r.lemma_bound},
                            {"bound_over_gap", ratio},
                            {"vacuous_above_gamma", r.vacuous_above_gamma},
                            {"finite_horizon_bound", r.finite_horizon_bound}};
  const std::string out = o.out.empty() ? o.run + "/bound.json" : o.out;
  WriteFileAtomic(out, j.dump(2) + "\n");
  fmt::print("Theorem 1 on {} (teacher {}), {} episodes, tau = {:.3f}, gamma = {}:\n", o.run, teacher_dir,
             o.episodes * static_cast<int>(o.seeds.size()), r.tau, r.gamma);
  fmt::print("  states visited by pi_mix {}; teacher acting in {:.1f} % of them\n", r.states, 100 * r.teacher_share);
  fmt::print("  delta = min pi_S(a|s): {:.3g} (quantiles 0.1% {:.3g}, 1% {:.3g}, 5% {:.3g})\n", r.delta_min,
             r.delta_q001, r.delta_q01, r.delta_q05);
  fmt::print("  omega = {:.3f}; E||pi_T - pi_S||_1 = {:.3f}; R_max = {:.3f}\n", r.omega, r.mean_l1, r.r_max);
  fmt::print("  J(pi_mix) = {:.3f} [{:.3f}, {:.3f}], J(pi_T) = {:.3f} [{:.3f}, {:.3f}], J(pi_S) = {:.3f}\n",
             r.j_mix.mean, r.j_mix.lo, r.j_mix.hi, r.j_teacher.mean, r.j_teacher.lo, r.j_teacher.hi, r.j_student.mean);
  fmt::print("  measured gap J(pi_mix) - J(pi_T) = {:.3f} [{:.3f}, {:.3f}]\n", r.gap.mean, r.gap.lo, r.gap.hi);
  fmt::print("  bound = {:.4g} ({:.3g} x the measured gap; with the 1% quantile of delta {:.4g}; before Pinsker "
             "{:.4g}; with H^2 for (1-gamma)^-2 {:.4g})\n",
             r.bound, ratio, r.bound_q01, r.lemma_bound, r.finite_horizon_bound);
  fmt::print("  the bound is below the trivial R_max/(1-gamma) only for gamma < {:.3f}{}\n", r.vacuous_above_gamma,
             r.vacuous_above_gamma <= 0 ? " (no discount: vacuous for every gamma)" : "");
  fmt::print("# wrote {}\n", out);
  return 0;
}

}  // namespace

Command AddBound(CLI::App& app) {
  auto o = std::make_shared<BoundCliOptions>();
  CLI::App* cmd = app.add_subcommand("bound", "Theorem 1: the return-deviation bound of an SRATRL run, measured");
  cmd->add_option("--run", o->run, "SRATRL run directory")->required();
  cmd->add_option("--teacher", o->teacher, "teacher run (default: the one in the run's train.json)");
  cmd->add_option("--episodes", o->episodes, "episodes per seed")->check(Range(1, 1000000))->capture_default_str();
  cmd->add_option("--seeds", o->seeds, "evaluation seeds")->delimiter(',')->check(SeedValue())->capture_default_str();
  cmd->add_option("--tau", o->tau, "takeover threshold (default: the run's final one)")->check(Range(0.0, 1.0));
  cmd->add_option("--out", o->out, "output JSON (default: RUN/bound.json)");
  return {cmd, [o] { return RunBound(*o); }};
}

}  // namespace sratrl::cli
