// What both training loops (the off-policy one and PPO's) share about a run directory: its lock, the first write
// or the resume check of config.toml and train.json, the training-episode tally, the greedy evaluation per epoch,
// recorded training episodes, the divergence stop, and the epoch commit (checkpoint first, then the files derived
// from it). Private to the rl library.
#pragma once

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include <cstdint>
#include <functional>
#include <initializer_list>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "checkpoint_io.h"
#include "sratrl/env/episode_json.h"
#include "sratrl/env/highway_env.h"
#include "sratrl/rl/trainer.h"

namespace sratrl::rl {

/// Holds OUT/.lock (flock; the kernel releases it when the process ends, killed or not) while a run trains, so that
/// a second process training into the same folder is refused instead of interleaving its writes with the first's.
class RunLock {
 public:
  explicit RunLock(const std::string& out);
  RunLock(RunLock&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}
  RunLock(const RunLock&) = delete;
  RunLock& operator=(const RunLock&) = delete;
  RunLock& operator=(RunLock&&) = delete;
  ~RunLock();

 private:
  int fd_ = -1;
};

/// The run's lock, and whether it resumes: a --resume of a run killed before its first checkpoint starts it afresh.
struct RunStart {
  RunLock lock;
  bool resume;
};

/// A new run writes config.toml and train.json; a resumed run must have been started with the same settings:
/// every key present in both the stored and the current files must agree, except the version and the step budget
/// (a run may be extended: RunFiles::Resume records the new plan), the thread count and parallel_critics (neither
/// changes a result). The refusal names every differing key with both values. Keys the stored file lacks (written
/// by an older version) are not compared. A --resume of a folder whose run has train.json but no checkpoint yet (it
/// was killed in its first epoch) starts it afresh: there is nothing to continue and nothing to keep. A folder
/// without checkpoint.pt that holds actor.pt, metrics.csv or episodes.csv (a finished or published run) is refused.
/// The lock is taken before anything is read or written; the caller holds it while it trains.
[[nodiscard]] RunStart WriteOrCheckRunFiles(const std::string& out, const env::EnvConfig& env_config,
                                            const nlohmann::json& train, bool resume);

/// train.json's keys that every method has (each trainer adds its own).
[[nodiscard]] nlohmann::json CommonTrainJson(const std::string& algo, const TrainConfig& c,
                                             const std::vector<std::int64_t>& hidden);

constexpr std::uint64_t kEvalSeedBase = 1000000000ULL;  // evaluation episodes never share seeds with training

struct EpisodeStats {
  double ret = 0, cost = 0, speed_sum = 0;
  std::int64_t steps = 0;

  void Add(const env::StepResult& r) {
    ret += r.reward;
    cost += r.cost;
    speed_sum += r.info.speed;
    ++steps;
  }
};

struct Evaluation {
  double ret = 0, cost = 0, crash = 0, velocity = 0;
};

/// Greedy evaluation of `act` on `episodes` fixed episodes (seeds kEvalSeedBase + k).
[[nodiscard]] Evaluation Evaluate(env::HighwayEnv& e, const std::function<int(const float*)>& act, int episodes);

/// Who drove a training episode, for its episodes.csv row (a method without a teacher: none of it).
struct TeacherColumns {
  double steps = 0, first_step = -1, cost = 0, takeovers = 0;
};

/// The training-episode bookkeeping of both loops: the running episode and the run's totals (checkpoint state), and
/// the sums of the episodes finished in this epoch (an epoch starts right after a commit, so they are not state).
struct EpisodeTally {
  EpisodeStats current;
  std::int64_t episodes = 0, crashes_total = 0;
  double cost_total = 0;
  double sum_ret = 0, sum_cost = 0, sum_vel = 0, crashes = 0;
  std::int64_t finished = 0;  // in this epoch

  void Step(const env::StepResult& r) { current.Add(r); }
  /// Ends the running episode at training step `t`, adds its episodes.csv row to `episodes_csv`; returns it.
  EpisodeStats EpisodeEnd(bool crashed, std::int64_t t, const TeacherColumns& teacher, std::string& episodes_csv);
  /// The row's columns that every method has: the epoch's training episodes, the greedy evaluation, the totals.
  void FillRow(EpochRow& row, std::size_t epoch, std::int64_t t, const Evaluation& ev) const;
  void StartEpoch() {
    sum_ret = sum_cost = sum_vel = crashes = 0;
    finished = 0;
  }
  [[nodiscard]] std::vector<double> State() const {
    return {static_cast<double>(episodes), current.ret, current.cost, current.speed_sum,
            static_cast<double>(current.steps), static_cast<double>(crashes_total), cost_total};
  }
  /// Also reads the 3 values of PPO checkpoints written before the tally (episodes, crashes, cost: PPO's episodes
  /// never cross an epoch).
  void SetState(const std::vector<double>& v);
};

/// TrainConfig::record_every_epochs for a training loop: the first episode that starts in epochs 1, 1 + K, ... is
/// written to OUT/train_episodes/epoch_E.json with who drove each step; one still running at its epoch's end is
/// dropped (so a run resumed from an epoch-end checkpoint writes the same files). Epochs count from 0 here.
class TrainingRecorder {
 public:
  TrainingRecorder(std::string out, std::int64_t every) : out_(std::move(out)), every_(every) {}
  void EpisodeStart(const env::HighwayEnv& e, std::int64_t epoch);
  void Step(const env::HighwayEnv& e, int action, const env::StepResult& r, bool teacher) {
    if (rec_) rec_->Record(e, action, &r, teacher ? "teacher" : "student");
  }
  void EpisodeEnd(std::int64_t epoch);
  void EpochEnd() {
    rec_.reset();
    recorded_ = false;
  }

 private:
  std::string out_;
  std::int64_t every_;
  std::unique_ptr<env::EpisodeRecorder> rec_;
  bool recorded_ = false;
};

/// Stops a run before a non-finite number reaches its actions or its next epoch commit (the checkpoint of the
/// previous epoch stays): the first named value, then every parameter of `modules`, that is NaN or infinite is
/// named with the epoch (counted from 1) in a one-line DivergedError.
using NamedModules = std::vector<std::pair<std::string, torch::nn::Module*>>;
void RequireFinite(std::int64_t epoch, std::initializer_list<std::pair<const char*, double>> values,
                   const NamedModules& modules, const std::string& out);

/// The rows of a run directory's CSV files. The epoch commit is the checkpoint (written atomically, first, and
/// holding every metrics and episodes row); actor.pt (the actor alone), then metrics.csv, episodes.csv and
/// timing.csv are written after it and again on --resume, so a kill between two writes never leaves a run whose
/// metrics are ahead of its checkpoint or its actor file (`reproduce` counts a run as finished by its metrics).
/// Wall times are not state: timing.csv's rows are not in the checkpoint (which stays identical between identical
/// runs) but kept from the file across a resume; the epoch's row is written just before its commit, so that no kill
/// loses it (found by the kill test: a kill between the commit and the CSV writes dropped that epoch's row).
struct EpochTiming {
  double wall_s = 0, env_steps = 0, env_s = 0, grad_steps = 0, grad_s = 0;
};
struct RunRows {
  std::vector<EpochRow> epochs;
  std::string episodes_csv, timing_csv;

  /// The epoch's commit: `row` and its timing join the rows; the checkpoint (the trainer's state from `save`, then
  /// the rows) is written atomically; then the files derived from it.
  void CommitEpoch(const EpochRow& row, const EpochTiming& timing, const std::string& out,
                   const std::function<void(torch::serialize::OutputArchive&)>& save, const torch::nn::Module& actor);
  /// --resume: the trainer's state (`load`, which returns the step count it restored) and the rows from the
  /// checkpoint, then the files derived from them again (heals a kill between the commit and the CSV writes). A
  /// checkpoint is written at epoch ends only, so its step count is its last row's.
  /// A total step count other than the run's is its new plan: refused below the steps already trained (a run is
  /// not cut back), else recorded in train.json (total_steps and a plan_changes entry).
  void Resume(const std::string& out, const std::function<std::int64_t(torch::serialize::InputArchive&)>& load,
              const torch::nn::Module& actor, std::int64_t total_steps);
  static void RecordPlan(const std::string& out, std::int64_t trained, std::int64_t total_steps);
  void WriteTiming(const std::string& out) const;
  /// The files derived from the checkpoint (timing.csv apart: it is written before the commit).
  void Write(const std::string& out, const torch::nn::Module& actor) const;
  void Save(torch::serialize::OutputArchive& a) const;
  /// The checkpoint's rows, and timing.csv's rows of the epochs the checkpoint holds (a row that does not parse,
  /// or of a later epoch, is dropped: those epochs are trained again).
  void Load(torch::serialize::InputArchive& a, const std::string& out);
  static constexpr const char* kTimingHeader = "epoch,wall_s,env_steps_per_s,grad_steps_per_s";
};

}  // namespace sratrl::rl
