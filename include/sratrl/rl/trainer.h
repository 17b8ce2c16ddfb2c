// The off-policy training loop of the SAC family (algorithms-spec §0.4) with per-epoch logging, atomic
// checkpoints and exact resume: a run resumed from epoch k ends with the same weights and the same metrics.csv
// as the uninterrupted run (single-threaded, same seed). Run directory:
//   config.toml   the env config          train.json   the training config, seed, version
//   metrics.csv   one row per epoch (deterministic columns only)
//   timing.csv    wall time, env steps/s, gradient steps/s per epoch
//   episodes.csv  one row per training episode (return, cost, crash, teacher steps, first intervention)
//   train_episodes/epoch_E.json  with record_every_epochs: recorded training episodes (who drove each step)
//   checkpoint.pt everything needed to continue (written atomically at every epoch end)
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "sratrl/core/methods.h"
#include "sratrl/env/config.h"
#include "sratrl/rl/guidance.h"
#include "sratrl/rl/sac_lag.h"

namespace sratrl::rl {

struct TrainConfig {
  Method method = Method::kSacLag;  // an off-policy method for OffPolicyTrainer (core/methods.h)
  std::string teacher;                   // run directory of the teacher (methods with needs_teacher)
  std::vector<std::string> command;      // the arguments that started the run (train.json; reproduce compares them)
  std::int64_t total_steps = 500000;     // [PAPER]
  std::int64_t epoch_steps = 4000;       // [PAPER]
  std::int64_t update_every = 100;       // [PAPER]: a phase of updates every 100 env steps ...
  std::int64_t updates_per_phase = 100;  // ... of 100 gradient steps (update-to-data ratio 1, spec §0.4)
  std::int64_t update_after = 1000;      // no gradient step before this many env steps
  std::int64_t batch = 256;              // [PAPER]
  std::int64_t buffer_capacity = 1000000;
  int eval_episodes = 10;  // greedy, student alone, on a separate env, at every epoch end
  // > 0: the first training episode that starts in epochs 1, 1 + K, 1 + 2K, ... is written to
  // train_episodes/epoch_E.json with who drove each step (teacher takeovers; `sratrl view` / `render`). An episode
  // still running at its epoch's end is dropped, so a resumed run writes the same files.
  std::int64_t record_every_epochs = 0;
  std::uint64_t seed = 0;
  int torch_threads = 1;
  SacLagConfig sac;  // obs_dim and episode_steps are filled from the env
  SratrlConfig sratrl;
  EgpoConfig egpo;
};

/// The columns of metrics.csv, in order (one X-macro so that the struct, the header and the parser agree).
#define SRATRL_EPOCH_COLUMNS(X)                                                                                     \
  X(epoch) X(env_steps) X(episodes) X(avg_return) X(avg_cost) X(crash_ratio) X(avg_velocity) X(eval_return)         \
  X(eval_cost) X(eval_crash_ratio) X(eval_velocity) X(multiplier) X(temperature) X(entropy) X(cost_estimate)       \
  X(loss_q) X(loss_qc) X(loss_pi) X(loss_alpha) X(train_crashes_total) X(train_cost_total) X(intervention_rate)    \
  X(threshold) X(eta) X(rho_teacher) X(teacher_share) X(shaping) X(takeovers_per_episode) X(train_crashes_student) \
  X(train_crashes_teacher) X(train_cost_student) X(train_cost_teacher) X(q_mean)

/// Columns are only appended (at the end of the list above): the rows of checkpoints written by earlier versions
/// have at least this many (those before q_mean, issue #30), and read the later columns as NaN.
inline constexpr int kEpochColumnsMin = 32;

/// One row of metrics.csv. Training-episode averages are over the episodes that ended in this epoch; train_* are
/// totals over all training episodes so far (training-time safety), split by who executed the step (a crash counts
/// for whoever executed the crashing step). intervention_rate is the fraction of this epoch's steps executed by the
/// teacher; threshold is SRATRL's tau after this epoch's update; eta, rho_teacher, teacher_share, shaping and q_mean
/// (the first reward critic's mean Q(s, a) on the minibatch: a diverging critic shows there first) are means over
/// this epoch's gradient steps; q_mean is NaN where there is none (PPO-Lag, rows written before the column).
struct EpochRow {
#define SRATRL_EPOCH_FIELD(name) double name = 0;
  SRATRL_EPOCH_COLUMNS(SRATRL_EPOCH_FIELD)
#undef SRATRL_EPOCH_FIELD
};

/// A training loop over a run directory: the off-policy one below, or PPO-Lag's (ppo_lag.h).
class Trainer {
 public:
  using EpochCallback = std::function<void(const EpochRow&, double wall_s)>;
  virtual ~Trainer() = default;
  /// Trains to total_steps; with resume, continues from out_dir/checkpoint.pt. `on_epoch` sees every new row.
  virtual void Run(bool resume, const EpochCallback& on_epoch) = 0;
  void Run(bool resume) { Run(resume, {}); }
  [[nodiscard]] virtual const std::vector<EpochRow>& rows() const = 0;
};

/// The loop of the SAC family (algorithms-spec §0.4); what differs between its methods is behind the method
/// interface of rl/methods/method.h.
class OffPolicyMethod;

class OffPolicyTrainer final : public Trainer {
 public:
  /// The method of config.method (its registry entry).
  OffPolicyTrainer(const env::EnvConfig& env_config, const TrainConfig& config, std::string out_dir);
  /// `method` instead (null: the registry's): a method under development, before it has a registry entry; the
  /// registry's facts about config.method (teacher, cost critic) still apply.
  OffPolicyTrainer(const env::EnvConfig& env_config, const TrainConfig& config, std::string out_dir,
                   std::unique_ptr<OffPolicyMethod> method);
  ~OffPolicyTrainer() override;
  using Trainer::Run;
  void Run(bool resume, const EpochCallback& on_epoch) override;
  [[nodiscard]] const std::vector<EpochRow>& rows() const override;
  [[nodiscard]] SacLag& learner();

 private:
  struct State;
  std::unique_ptr<State> s_;
};

/// metrics.csv header, one formatted row (shortest round-trip doubles), and the parser of such rows.
[[nodiscard]] std::string EpochCsvHeader();
[[nodiscard]] std::string EpochCsvLine(const EpochRow& r);
[[nodiscard]] std::vector<EpochRow> ParseEpochCsv(const std::string& csv_without_header);

}  // namespace sratrl::rl
