// PPO-Lag and PID-Lag for discrete actions (algorithms-spec §3, OmniSafe PPOLag / CPPOPID): a categorical actor and
// separate reward and cost value networks (tanh MLPs), 4000-step on-policy epochs with the env reset at each, GAE for
// reward and cost, the clipped surrogate on (A_r - lambda A_c) / (1 + lambda), and the multiplier updated first in
// each epoch from the mean cost of the last 100 finished episodes (projected Adam, or the PID-Lagrangian).
// The run directory has the layout of the SAC-family trainer (trainer.h), so eval, export and reports read both.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "sratrl/env/config.h"
#include "sratrl/rl/lagrange.h"
#include "sratrl/rl/trainer.h"

namespace sratrl::rl {

/// PPO's multiplier rule: projected Adam ("naive") or the PID-Lagrangian of Stooke et al. ("pid").
enum class PpoLagrangian { kNaive, kPid };
[[nodiscard]] const char* PpoLagrangianName(PpoLagrangian l);
/// InputError for another name.
[[nodiscard]] PpoLagrangian ParsePpoLagrangian(const std::string& name);

struct PpoLagConfig {
  std::vector<std::int64_t> hidden = {64, 64};  // tanh (OmniSafe defaults)
  double lr = 3e-4;                             // actor and both value networks
  double gamma = 0.99, lambda_gae_reward = 0.95, lambda_gae_cost = 0.95;
  double clip_ratio = 0.2;
  double target_kl = 0.02;  // early stop of the update passes
  double entropy_coef = 0.01;  // [DECISION] spec §3.8: categorical policies collapse without it
  double grad_clip = 40.0;
  double critic_l2 = 0.001;
  std::int64_t update_iters = 40, minibatch = 64;
  bool linear_lr_decay = true;  // the actor's lr falls linearly to 0 over the run
  PpoLagrangian lagrangian = PpoLagrangian::kNaive;
  double cost_limit = 1.0;           // d, the same for every method (the CLI copies SAC-Lag's)
  double lambda_init = 0.001, lambda_lr = 0.035;
  std::int64_t episode_window = 100;
  // PID gains: OmniSafe's 0.1 / 0.01 / 0.01 were tuned for a limit of 25; scaled by 25 / d = 5 for d = 5 (spec §3.7).
  double kp = 0.5, ki = 0.05, kd = 0.05;
  std::int64_t d_delay = 10;
  double pid_ema_p = 0.95, pid_ema_d = 0.95, penalty_max = 100.0;

  /// The multiplier this config implies (rl/lagrange.h): projected Adam or the PID-Lagrangian, once per epoch from
  /// the mean cost of the last `episode_window` finished episodes.
  [[nodiscard]] LagrangeConfig Multiplier() const;
};

/// GAE over one path (spec §3.3): x rewards or costs, v the values of its states, bootstrap V after the last step.
/// Returns advantages; the value targets are advantages + v.
[[nodiscard]] std::vector<double> Gae(const std::vector<double>& x, const std::vector<double>& v, double bootstrap,
                                      double gamma, double lambda);

class PpoTrainer final : public Trainer {
 public:
  PpoTrainer(const env::EnvConfig& env_config, const TrainConfig& train, const PpoLagConfig& ppo, std::string out_dir);
  ~PpoTrainer() override;
  using Trainer::Run;
  void Run(bool resume, const EpochCallback& on_epoch) override;
  [[nodiscard]] const std::vector<EpochRow>& rows() const override;
  [[nodiscard]] double lambda() const;

 private:
  struct State;
  std::unique_ptr<State> s_;
};

/// The trainer of `train.method` (its registry entry's loop); both validate before anything is written.
[[nodiscard]] std::unique_ptr<Trainer> MakeTrainer(const env::EnvConfig& env_config, const TrainConfig& train,
                                                   const PpoLagConfig& ppo, std::string out_dir);

}  // namespace sratrl::rl
