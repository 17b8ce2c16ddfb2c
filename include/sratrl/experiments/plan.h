// The paper's experimental programme (sections VII-VIII) as a list of independent jobs: the teacher on `source`,
// the initial student, SRATRL and the four baselines on `lanechange` medium, the ablations, the r* sensitivity, and
// the evaluation of every final policy on low / medium / high density with identical episodes, and of the
// methods' final policies on the recorded US-101 windows (Table III). Each job is one
// `sratrl` command line with its own run directory; a job is done when its output is complete, so a killed
// programme resumes where it stopped. No LibTorch here: the plan, the scheduler and the report read files only.
#pragma once

#include "sratrl/core/methods.h"

#include <cstdint>
#include <string>
#include <vector>

namespace sratrl::experiments {

struct Budget {
  std::string name;                  // smoke | quick | full
  std::int64_t teacher_steps = 0;    // the teacher's training steps on `source`
  std::int64_t student_steps = 0;    // every method's training steps on `lanechange`
  std::int64_t epoch_steps = 4000;   // [PAPER]
  std::int64_t update_after = 1000;  // spec §0.4
  int epoch_eval_episodes = 10;      // greedy evaluation at each epoch end (training curves)
  int record_every_epochs = 5;       // students: a training episode every 5 epochs, with the teacher's takeovers
  std::vector<std::uint64_t> main_seeds, ablation_seeds;  // training seeds
  int eval_episodes = 100;                                // final evaluation: episodes per evaluation seed
  std::vector<std::uint64_t> eval_seeds = {0, 1, 2};
  bool ablations = true;  // progressive and per-component ablations, r* sensitivity
  std::vector<std::string> methods = ComparedMethodNames();  // the registry's compared methods
  std::string ngsim;  // folder of recorded US-101 windows (absolute): Table III evaluations; empty: none
  // The SAC family's `train --precision` (ppo-lag always trains in fp32); "fp32" adds no flag, so the default
  // programme's commands stay as they were.
  std::string precision = "fp32";
  // The SAC family's `train --engine`; the default (kDefaultEngine) adds no flag.
  std::string engine{kDefaultEngine};
  // The teacher's engine when it is not the students' (empty: theirs): students on one engine can learn from a
  // teacher trained on the other, so that the engines' runs share one teacher (the learning check of issue #29).
  std::string teacher_engine;
  [[nodiscard]] const std::string& TeacherEngine() const { return teacher_engine.empty() ? engine : teacher_engine; }
  // The target task every student trains and is evaluated on (issue #28: the calibrated one; "lanechange" is the
  // task of every result before it).
  std::string scenario = "lanechange-cal";
  // The teacher on `source`: "sac" (the paper's: no cost critic, intrinsic reward only) or "sac-lag".
  std::string teacher_algo = "sac";
  // The SAC family's gradient steps per update phase (every 100 env steps): 0 = the trainer's default (100, WCSAC's
  // reading: update-to-data 1); 1 = the paper's literal reading, one mini-batch per 100 steps. PPO-Lag is unchanged.
  int updates_per_phase = 0;
};

/// The named budgets: smoke (minutes, CI), quick (about an hour on 2 cores), full (the paper's 5e5 steps).
[[nodiscard]] Budget BudgetByName(const std::string& name);

struct Job {
  std::string name;               // unique, e.g. "train sratrl_s0" or "eval sratrl_s0 high"
  std::string run;                // run directory name under runs/
  std::vector<std::string> args;  // arguments of `sratrl` (without the program), paths relative to the output dir
  std::vector<std::string> deps;  // names of the jobs that must be done first
  int stage = 0;                  // 0 teacher and initial student, 1 students, 2 evaluations
  double weight = 1;              // relative cost, for the ETA
  bool is_train = false;
  std::int64_t steps = 0;  // train jobs: finished when metrics.csv reaches this many env steps
  std::string output;      // eval jobs: finished when this file exists (relative to the output dir)
};

/// The SRATRL variants of the ablations (Tables IV and V) and the r* sweep (Fig. 7): the run name's variant, the
/// label the report prints, and the `train` flags that make it. One table for the plan and the report.
struct AblationVariant {
  std::string name, label;
  std::vector<std::string> flags;
};
[[nodiscard]] const std::vector<AblationVariant>& AblationVariants();

/// Every job of the programme under `budget`.
[[nodiscard]] std::vector<Job> Plan(const Budget& budget);

/// The order in which a local runner considers the jobs that are ready: evaluations (seconds to minutes each)
/// before trainings, each in plan order, so a run is evaluated as soon as it finishes, not after every training.
[[nodiscard]] std::vector<const Job*> LaunchOrder(const std::vector<Job>& jobs);

/// Whether a job's output is complete in `out_dir`, and whether a train job has a checkpoint to resume.
[[nodiscard]] bool JobDone(const Job& job, const std::string& out_dir);
[[nodiscard]] bool JobResumable(const Job& job, const std::string& out_dir);
/// How far a job is, in [0, 1]: a train job's env steps in metrics.csv over its steps; an eval job 0 or 1.
[[nodiscard]] double JobProgress(const Job& job, const std::string& out_dir);
/// The arguments to run now: the job's own, with --resume when a partial run exists.
[[nodiscard]] std::vector<std::string> JobCommand(const Job& job, const std::string& out_dir);

/// Where `out_dir` holds results of another plan than `jobs`: a train run started with other arguments (train.json's
/// "command"; for runs from before it, another step count), an evaluation or bound of other episodes or seeds. One
/// line per job, naming the run and each differing option with both values; empty when everything there agrees.
[[nodiscard]] std::vector<std::string> PlanDifferences(const std::vector<Job>& jobs, const std::string& out_dir);

/// The variant of a run directory name ("sratrl-no-ci_s2" -> "sratrl-no-ci") and its seed.
[[nodiscard]] std::string RunVariant(const std::string& run);

/// Writes a Slurm array job per stage, the report step and submit.sh that chains them with afterok dependencies.
/// Every array task runs `sratrl reproduce --job-index I` with the same budget, so it skips or resumes like a
/// local run. `reproduce_args` are the arguments that select the budget and overrides.
void EmitSlurm(const std::vector<Job>& jobs, const std::string& slurm_dir, const std::string& out_dir,
               const std::string& sratrl_binary, const std::vector<std::string>& reproduce_args);

}  // namespace sratrl::experiments
