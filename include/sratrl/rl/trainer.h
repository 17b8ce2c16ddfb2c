// The off-policy training loop of the SAC family (algorithms-spec §0.4) with per-epoch logging, atomic
// checkpoints and exact resume: a run resumed from epoch k ends with the same weights and the same metrics.csv
// as the uninterrupted run (single-threaded, same seed). Run directory:
//   config.toml   the env config          train.json   the training config, seed, version
//   metrics.csv   one row per epoch (deterministic columns only)
//   timing.csv    wall time, env steps/s, gradient steps/s per epoch
//   checkpoint.pt everything needed to continue (written atomically at every epoch end)
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "sratrl/env/config.h"
#include "sratrl/rl/sac_lag.h"

namespace sratrl::rl {

struct TrainConfig {
  std::string algo = "sac-lag";          // "sac-lag" or "sac" (no cost critic, no multiplier)
  std::int64_t total_steps = 500000;     // [PAPER]
  std::int64_t epoch_steps = 4000;       // [PAPER]
  std::int64_t update_every = 100;       // [PAPER]: a phase of updates every 100 env steps ...
  std::int64_t updates_per_phase = 100;  // ... of 100 gradient steps (update-to-data ratio 1, spec §0.4)
  std::int64_t update_after = 1000;      // no gradient step before this many env steps
  std::int64_t batch = 256;              // [PAPER]
  std::int64_t buffer_capacity = 1000000;
  int eval_episodes = 10;  // greedy, on a separate env, at every epoch end
  std::uint64_t seed = 0;
  int torch_threads = 1;
  SacLagConfig sac;  // obs_dim and episode_steps are filled from the env
};

/// One row of metrics.csv.
struct EpochRow {
  std::int64_t epoch = 0, env_steps = 0, episodes = 0;
  double avg_return = 0, avg_cost = 0, crash_ratio = 0, avg_velocity = 0;  // training episodes of this epoch
  double eval_return = 0, eval_cost = 0, eval_crash_ratio = 0, eval_velocity = 0;
  double multiplier = 0, temperature = 0, entropy = 0, cost_estimate = 0;
  double loss_q = 0, loss_qc = 0, loss_pi = 0, loss_alpha = 0;
  std::int64_t train_crashes_total = 0;  // training-time safety: crashes and cost over all training episodes so far
  double train_cost_total = 0;
};

class Trainer {
 public:
  Trainer(const env::EnvConfig& env_config, const TrainConfig& config, std::string out_dir);
  ~Trainer();

  /// Trains to total_steps; with resume, continues from out_dir/checkpoint.pt. `on_epoch` sees every new row.
  void Run(bool resume, const std::function<void(const EpochRow&, double wall_s)>& on_epoch = {});

  [[nodiscard]] const std::vector<EpochRow>& rows() const;
  [[nodiscard]] SacLag& learner();

 private:
  struct State;
  std::unique_ptr<State> s_;
};

/// metrics.csv header and one formatted row (shortest round-trip doubles).
[[nodiscard]] std::string EpochCsvHeader();
[[nodiscard]] std::string EpochCsvLine(const EpochRow& r);

}  // namespace sratrl::rl
