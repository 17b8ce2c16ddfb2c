// `sratrl reproduce` (the paper's programme as parallel, resumable jobs, or as a Slurm array script) and
// `sratrl report` (tables and figures from any folder of finished runs).
#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <thread>

#include "commands.h"
#include "local_runner.h"
#include "sratrl/core/atomic_file.h"
#include "sratrl/core/check.h"
#include "sratrl/core/methods.h"
#include "sratrl/experiments/plan.h"
#include "sratrl/experiments/report.h"

namespace sratrl::cli {
namespace {

namespace fs = std::filesystem;
using experiments::Job;

struct ReproduceOptions {
  std::string budget = "smoke";
  std::string out = "repro";
  std::vector<std::uint64_t> seeds, ablation_seeds, eval_seeds;
  std::int64_t steps = 0, teacher_steps = 0;
  int eval_episodes = 0;
  std::vector<std::string> methods;
  bool no_ablations = false;
  std::string ngsim = "auto";
  std::string precision;
  std::string engine, teacher_engine;
  std::string scenario, teacher_algo, cadence;
  int jobs = 0;
  double progress_seconds = 60;
  std::string emit_slurm;
  int stage = -1, job_index = -1;
  bool dry_run = false;
  std::vector<std::string> argv;  // the budget-selecting arguments, for Slurm and report.md
};

experiments::ReportOptions ReportOptionsFor(const std::string& command_line) {
  experiments::ReportOptions r;
  r.figures_script = SRATRL_SOURCE_DIR "/scripts/figures.py";
  r.python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";  // Debian's, with matplotlib
  r.command_line = command_line;
  return r;
}

experiments::Budget ResolveBudget(const ReproduceOptions& o) {
  experiments::Budget b = experiments::BudgetByName(o.budget);
  RefuseDuplicates("--seeds", o.seeds);
  RefuseDuplicates("--ablation-seeds", o.ablation_seeds);
  RefuseDuplicates("--eval-seeds", o.eval_seeds);
  RefuseDuplicates("--methods", o.methods);
  if (!o.seeds.empty()) b.main_seeds = o.seeds;
  if (!o.ablation_seeds.empty()) b.ablation_seeds = o.ablation_seeds;
  if (!o.eval_seeds.empty()) b.eval_seeds = o.eval_seeds;
  if (o.steps > 0) b.student_steps = o.steps;
  if (o.teacher_steps > 0) b.teacher_steps = o.teacher_steps;
  if (o.eval_episodes > 0) b.eval_episodes = o.eval_episodes;
  if (!o.methods.empty()) b.methods = o.methods;
  if (o.no_ablations) b.ablations = false;
  if (!o.precision.empty()) b.precision = o.precision;
  if (!o.engine.empty()) b.engine = o.engine;
  if (!o.teacher_engine.empty()) b.teacher_engine = o.teacher_engine;
  if (!o.scenario.empty()) b.scenario = o.scenario;
  if (!o.teacher_algo.empty()) b.teacher_algo = o.teacher_algo;
  if (o.cadence == "literal") b.updates_per_phase = 1;
  // The recorded windows: ../shared next to the source tree unless named; "none" leaves Table III out.
  const std::string windows = o.ngsim == "auto" ? SRATRL_SOURCE_DIR "/../shared/data/ngsim/commonroad" : o.ngsim;
  if (o.ngsim != "none" && fs::is_directory(windows)) {
    b.ngsim = fs::canonical(windows).string();
  } else if (o.ngsim != "none" && o.ngsim != "auto") {
    throw InputError(fmt::format("--ngsim: '{}' is not a folder", o.ngsim));
  }
  return b;
}

std::string Joined(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& a : v) s += (s.empty() ? "" : " ") + a;
  return s;
}

// Results of another plan in --out would be reused (a finished run counts as done) while report.md states the new
// plan: refused, naming each job and option, before anything is written.
void RefuseOtherPlans(const std::vector<Job>& jobs, const std::string& out) {
  const std::vector<std::string> d = experiments::PlanDifferences(jobs, out);
  if (d.empty()) return;
  std::string list;
  for (std::size_t k = 0; k < d.size() && k < 8; ++k) list += "\n  " + d[k];
  if (d.size() > 8) list += fmt::format("\n  ... and {} more", d.size() - 8);
  throw InputError(fmt::format("'{}' holds results of another plan ({} jobs differ; recorded -> requested):{}\nrerun "
                               "with the options they were made with, or reproduce into another --out",
                               out, d.size(), list));
}

int Reproduce(const ReproduceOptions& o) {
  const experiments::Budget b = ResolveBudget(o);
  const std::vector<Job> jobs = experiments::Plan(b);
  const std::string command = "sratrl reproduce " + Joined(o.argv);
  if (o.dry_run) {
    for (const Job& j : jobs) fmt::print("stage {} | {} | sratrl {}\n", j.stage, j.name, Joined(j.args));
    return 0;
  }
  if (!o.emit_slurm.empty()) {
    experiments::EmitSlurm(jobs, o.emit_slurm, o.out, SelfPath(), o.argv);
    fmt::print("wrote {0}/submit.sh ({0}/stage*.sbatch, report.sbatch, jobs.txt): run `bash {0}/submit.sh`\n",
               o.emit_slurm);
    return 0;
  }
  if (o.stage >= 0 || o.job_index >= 0) {
    std::vector<const Job*> stage;
    for (const Job& j : jobs) {
      if (j.stage == o.stage) stage.push_back(&j);
    }
    if (o.job_index < 0 || o.job_index >= static_cast<int>(stage.size())) {
      throw InputError(fmt::format("--job-index {} is outside stage {} (0..{})", o.job_index, o.stage,
                                   static_cast<int>(stage.size()) - 1));
    }
    const Job& job = *stage[static_cast<std::size_t>(o.job_index)];
    RefuseOtherPlans({job}, o.out);
    fs::create_directories(o.out + "/runs");
    return RunOne(job, o.out);
  }
  RefuseOtherPlans(jobs, o.out);
  fs::create_directories(o.out + "/runs");
  nlohmann::json programme = {{"version", SRATRL_VERSION}, {"command", command}, {"budget", b.name},
                              {"teacher_steps", b.teacher_steps}, {"student_steps", b.student_steps},
                              {"main_seeds", b.main_seeds}, {"ablation_seeds", b.ablation_seeds},
                              {"eval_seeds", b.eval_seeds}, {"eval_episodes", b.eval_episodes},
                              {"methods", b.methods}, {"ablations", b.ablations}, {"scenario", b.scenario},
                              {"teacher_algo", b.teacher_algo}, {"updates_per_phase", b.updates_per_phase},
                              {"engine", b.engine}, {"teacher_engine", b.TeacherEngine()}};
  for (const Job& j : jobs) programme["jobs"].push_back({{"name", j.name}, {"command", "sratrl " + Joined(j.args)}});
  WriteFileAtomic(o.out + "/programme.json", programme.dump(2) + "\n");
  const int parallel = o.jobs > 0 ? o.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const auto t0 = std::chrono::steady_clock::now();
  const int rc = RunAll(jobs, o.out, parallel, o.progress_seconds);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string report = experiments::WriteReport(o.out, ReportOptionsFor(command));
  fmt::print("# programme wall time {:.1f} min\nreport: {}\n", wall / 60, report);
  return rc;
}

}  // namespace

Command AddReproduce(CLI::App& app) {
  auto o = std::make_shared<ReproduceOptions>();
  CLI::App* cmd = app.add_subcommand("reproduce", "run the paper's experiments (parallel, resumable) and write a report");
  cmd->add_option("--budget", o->budget, "smoke (minutes) | quick (about an hour on 2 cores) | full (5e5 steps)")
      ->check(CLI::IsMember({"smoke", "quick", "full"}))
      ->capture_default_str();
  cmd->add_option("--out", o->out, "output folder (runs/, tables/, figures/, report.md)")->capture_default_str();
  cmd->add_option("--seeds", o->seeds, "training seeds of the main comparison")->delimiter(',')->check(SeedValue());
  cmd->add_option("--ablation-seeds", o->ablation_seeds, "training seeds of ablations and sensitivity")
      ->delimiter(',')
      ->check(SeedValue());
  cmd->add_option("--eval-seeds", o->eval_seeds, "evaluation seeds")->delimiter(',')->check(SeedValue());
  cmd->add_option("--steps", o->steps, "training steps of every student")->check(Range(1, 1000000000));
  cmd->add_option("--teacher-steps", o->teacher_steps, "training steps of the teacher")->check(Range(1, 1000000000));
  cmd->add_option("--eval-episodes", o->eval_episodes, "evaluation episodes per seed")->check(Range(1, 1000000));
  cmd->add_option("--methods", o->methods, "methods of the comparison (sratrl,sac-lag,ppo-lag,egpo,ft)")
      ->delimiter(',');
  cmd->add_flag("--no-ablations", o->no_ablations, "skip the ablations and the r* sensitivity");
  cmd->add_option("--ngsim", o->ngsim,
                  "folder of recorded US-101 windows for Table III (auto: ../shared/data/ngsim/commonroad next to "
                  "the sources, when there; none: skip)")
      ->capture_default_str();
  cmd->add_option("--precision", o->precision,
                  "fp32 | bf16: the SAC family's hidden products (train --precision; default fp32)")
      ->check(CLI::IsMember({"fp32", "bf16"}));
  cmd->add_option("--engine", o->engine,
                  "native | torch: the SAC family's gradient step (train --engine; default native)")
      ->check(CLI::IsMember({"torch", "native"}));
  cmd->add_option("--teacher-engine", o->teacher_engine,
                  "native | torch: the teacher's gradient step when it is not the students' (default: --engine)")
      ->check(CLI::IsMember({"torch", "native"}));
  cmd->add_option("--scenario", o->scenario,
                  "the target task (default lanechange-cal; lanechange: the task of the results before issue #28)")
      ->check(CLI::IsMember({"lanechange", "lanechange-cal"}));
  cmd->add_option("--teacher-algo", o->teacher_algo, "the teacher on source: sac (the paper's, default) | sac-lag")
      ->check(CLI::IsMember(TeacherMethodNames()));
  cmd->add_option("--cadence", o->cadence,
                  "the SAC family's updates: utd1 (100 gradient steps every 100 env steps, default) | literal (one "
                  "mini-batch every 100 env steps, the paper's words)")
      ->check(CLI::IsMember({"utd1", "literal"}));
  cmd->add_option("--jobs", o->jobs, "jobs in parallel (default: the number of cores)")->check(Range(1, 1024));
  cmd->add_option("--progress-seconds", o->progress_seconds, "print the running jobs' progress this often")
      ->check(Range(0.1, 86400.0))
      ->capture_default_str();
  cmd->add_option("--emit-slurm", o->emit_slurm, "write Slurm array scripts to this folder instead of running");
  cmd->add_option("--stage", o->stage, "with --job-index: run one job of this stage (Slurm array tasks)")
      ->check(Range(0, 2));
  cmd->add_option("--job-index", o->job_index, "index of the job within --stage")->check(Range(0, 1000000));
  cmd->add_flag("--dry-run", o->dry_run, "list the jobs and their commands");
  return {cmd, [o, cmd] {
            // The arguments that define the programme (not where or how it runs), for Slurm tasks and report.md.
            for (const char* name : {"--budget", "--seeds", "--ablation-seeds", "--eval-seeds", "--steps",
                                     "--teacher-steps", "--eval-episodes", "--methods", "--ngsim", "--precision",
                                     "--engine", "--teacher-engine", "--scenario", "--teacher-algo", "--cadence"}) {
              const CLI::Option* opt = cmd->get_option(name);
              if (opt->count() == 0 && std::string(name) != "--budget") continue;
              o->argv.emplace_back(name);
              std::string value;
              for (const std::string& r : opt->reduced_results()) value += (value.empty() ? "" : ",") + r;
              o->argv.push_back(value.empty() ? o->budget : value);
            }
            if (o->no_ablations) o->argv.emplace_back("--no-ablations");
            return Reproduce(*o);
          }};
}

Command AddReport(CLI::App& app) {
  auto dir = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand("report", "aggregate a folder of runs (DIR/runs/*) into tables, figures, report.md");
  cmd->add_option("dir", *dir, "folder holding runs/")->required();
  return {cmd, [dir] {
            const std::string path = experiments::WriteReport(*dir, ReportOptionsFor("sratrl report " + *dir));
            fmt::print("report: {}\n", path);
            return 0;
          }};
}

}  // namespace sratrl::cli
