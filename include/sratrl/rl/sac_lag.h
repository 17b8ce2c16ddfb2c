// Discrete SAC with a Lagrangian cost constraint (algorithms-spec §1, §2): twin reward critics, one cost critic,
// polyak targets, automatic temperature toward kappa_H log|A|, and the multiplier beta = softplus(zeta) updated every
// gradient step from the Q-scale budget b (mode A), or lambda >= 0 from recent episode costs (mode B).
// With `use_cost = false` it is plain discrete SAC. The same update carries the per-row terms of the methods built on
// it (spec §4.3, §6.6): SRATRL's shaping beta log pi_T(a|s) in the reward target and its compatibility weights rho on
// teacher rows, and EGPO-D's conservative term on takeover rows; each is off by default.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sratrl/rl/flat_params.h"
#include "sratrl/rl/lagrange.h"
#include "sratrl/rl/native_mlp.h"
#include "sratrl/rl/networks.h"
#include "sratrl/rl/replay_buffer.h"

namespace sratrl::rl {

/// How the SAC family's multiplier is driven: "q_budget" (mode A: softplus beta from the cost critic every gradient
/// step), "episode" (mode B: projected lambda from recent episode costs every update phase) or "external"
/// (`multiplier` is a full LagrangeConfig that the trainer updates, e.g. EGPO's PID on takeovers).
enum class LagrangeMode { kQBudget, kEpisode, kExternal };
[[nodiscard]] const char* LagrangeModeName(LagrangeMode m);
/// InputError for another name.
[[nodiscard]] LagrangeMode ParseLagrangeMode(const std::string& name);

/// Which code computes a gradient step: kTorch, LibTorch's operators (the reference); kNative, oneDNN primitives
/// for the networks and fused loops for the losses (native_mlp.h, sac_lag_native.cc) on the same parameter,
/// gradient and optimiser buffers, so checkpoints, Adam, clipping, Polyak and the multiplier are shared.
enum class Engine { kTorch, kNative };
[[nodiscard]] const char* EngineName(Engine e);
/// InputError for another name.
[[nodiscard]] Engine ParseEngine(const std::string& name);

struct SacLagConfig {
  std::int64_t obs_dim = 25;
  std::int64_t num_actions = 5;
  std::vector<std::int64_t> hidden = {256, 256};
  double gamma = 0.99;           // [PAPER]
  double lr_actor = 1e-4;        // [PAPER]
  double lr_critic = 1e-4;       // [PAPER]
  double lr_cost_critic = 1e-4;  // [PAPER]
  double lr_alpha = 1e-4;
  double lr_beta = 5e-3;  // mode A dual step (Adam on zeta); one step moves zeta (and beta) by at most lr_beta
  double adam_eps = 1e-4;
  // Mode A's dual: Adam eps 1e-8 keeps its step ~lr_beta in the sign direction however small sigma(zeta) gets (the
  // networks' 1e-4 made it ~1e-5 at zeta = -14), and beta >= beta_min bounds the slack wind-up (lagrange.h).
  double dual_adam_eps = 1e-8;
  double beta_min = 1e-3;
  double polyak = 0.005;              // tau_p per gradient step
  double target_entropy_scale = 0.5;  // kappa_H: target entropy = kappa_H ln |A|
  double init_log_alpha = 0.0;
  double init_zeta = 0.0;                  // beta_0 = softplus(0) = ln 2
  double grad_clip = 40.0;                 // global norm per network
  Precision precision = Precision::kFp32;  // of the networks' hidden products (networks.h)
  // Update the reward critics and the cost critic as two concurrent tasks (the second on LibTorch's inter-op pool);
  // bit-identical to the serial order (tested), faster only with a free core.
  bool parallel_critics = false;
  // The training passes' backward by hand (MlpImpl::ForwardTape / Backward; autograd only from the loss to the
  // networks' outputs); bit-identical to autograd through the whole networks (false, the reference; tested).
  bool hand_backward = true;
  Engine engine = Engine::kTorch;  // kNative runs the critics serially (parallel_critics is the torch path's)
  bool critic_layer_norm = true;  // LayerNorm after each hidden layer of the critics (networks.h; docs/learning.md)
  // Option (off by default): clip the critics' targets to the range the true values can take, given the per-step
  // reward range [reward_min, reward_max] and cost range [0, cost_max]: soft Q in [r_min + shaping_min,
  // r_max + alpha ln|A|] / (1 - gamma), Q_c in [0, c_max / (1 - gamma)]. Cuts the feedback loop of a diverging
  // bootstrap (docs/results/HISTORY.md, "Divergence").
  bool clip_targets = false;
  double reward_min = -1.45, reward_max = 1.0, cost_max = 1.0;
  bool normalize_actor = false;            // divide the actor loss by (1 + beta)
  bool use_cost = true;                    // false: plain discrete SAC
  LagrangeMode lagrange_mode = LagrangeMode::kQBudget;
  double cost_limit = 1.0;          // d: allowed expected undiscounted episode cost (docs/learning.md: the sweep)
  // The cost critic's horizon. true ("episode", the default; docs/learning.md, the d sweep): Q_c(s, t/T, a) has the
  // normalised episode time as an extra input and no bootstrap past the time limit, undiscounted, so Q_c at t = 0
  // is the expected episode cost from there; J_c is its mean over the batch's rows with t = 0 and b = d.
  // false ("bootstrap"): Q_c(s, a) bootstraps through the time limit with gamma, b = QBudget() below.
  bool episodic_cost = true;
  std::int64_t episode_steps = 30;  // T, for the budget conversion
  double lambda_init = 0.001;       // mode B
  double lambda_lr = 1e-5;          // mode B
  bool student_rows_estimate = false;  // mode A: J_c over the student's rows (source = 0) only, not the whole batch
  LagrangeConfig multiplier;           // "external" only

  // SRATRL (spec §6.6). Rows with source = 1 were executed by the teacher; extra = log pi_T(a|s) for every row.
  bool value_shaping = false;     // RS: y = r + beta max(log pi_T(a|s), logp_floor) + gamma V'
  bool compat_weighting = false;  // CW: rho = clip(exp(log pi_S - log pi_T), rho_min, rho_max) on teacher rows
  bool rho_on_cost_critic = true;  // CW also weights the cost critic's loss (the paper's Algorithm 1)
  double rho_min = 0.1, rho_max = 1.0, logp_floor = -10.0;
  // EGPO-D (spec §4.3): source = takeover flag, extra = the student's proposed action a_S.
  double alpha_cql = 0.0;  // > 0: L_Q = 0.5 MSE - alpha_cql mean[takeover (Q(s, a_exec) - Q(s, a_S))]

  /// Mode A budget on the scale of what the cost critic estimates: d with episodic_cost, else
  /// b = (d / T) / (1 - gamma). The bootstrapped critic goes on through the time limit (truncation is not terminal
  /// and the observation has no time), so Q_c is the infinite-horizon discounted cost, c / (1 - gamma) for a steady
  /// per-step cost c; d per T steps is c = d / T.
  /// (WCSAC's (d / T)(1 - gamma^T)/(1 - gamma) assumes the sum stops after T steps: spec §2.1, ERRATUM.)
  [[nodiscard]] double QBudget() const;
  /// The multiplier rule, cadence and constants that this config implies.
  [[nodiscard]] LagrangeConfig Multiplier() const;
};

/// The SAC family's networks under a config: the actor, a reward critic, the cost critic.
enum class Network { kActor, kRewardCritic, kCostCritic };
/// Its architecture, for both engines: the critics have LayerNorm when configured, and with the episodic cost
/// horizon the cost critic's input has the episode time appended; bf16 as the config's precision.
[[nodiscard]] native::MlpShape NetworkShape(const SacLagConfig& c, Network which);

/// Named metrics of one gradient step.
struct UpdateMetrics {
  double loss_q = 0, loss_qc = 0, loss_pi = 0, loss_alpha = 0, loss_zeta = 0;
  double alpha = 0, beta = 0, entropy = 0, cost_estimate = 0, q_mean = 0;
  double teacher_share = 0;  // fraction of rows with source = 1
  double rho_teacher = 0;    // mean rho over teacher rows (0 when there are none or CW is off)
  double shaping = 0;        // mean beta max(log pi_T, floor) added to the reward target
};

/// SRATRL's rho (spec §6.6): clip(exp(log pi_S - log pi_T), rho_min, rho_max) where from_teacher = 1, else 1; no grad.
[[nodiscard]] torch::Tensor CompatibilityWeights(const torch::Tensor& logp_student, const torch::Tensor& logp_teacher,
                                                 const torch::Tensor& from_teacher, double rho_min, double rho_max);

/// The targets of one gradient step, with the current networks: the reward critics' y, the cost critic's yc
/// (undefined without cost) and SRATRL's rho (undefined: all 1).
struct UpdateTargets {
  torch::Tensor y, yc, rho;
};

class SacLag {
 public:
  explicit SacLag(const SacLagConfig& config, std::uint64_t seed);

  /// One gradient step on a minibatch (order of spec §2.6).
  UpdateMetrics Update(const Batch& batch);

  /// The reward-critic target y = r [+ beta max(extra, floor)] + gamma (1 - term) V'(s') and the cost-critic target
  /// (no shaping, no entropy), with the current networks and scalars (no gradient).
  [[nodiscard]] torch::Tensor RewardTarget(const Batch& batch);
  [[nodiscard]] torch::Tensor CostTarget(const Batch& batch);

  /// Action for one observation: sampled from pi (greedy = argmax of the logits).
  std::int64_t Act(const float* obs, bool greedy);
  /// Action probabilities for a batch of observations [B, D] (no gradient).
  [[nodiscard]] torch::Tensor Probabilities(const torch::Tensor& obs);

  /// The Lagrange multiplier; the trainer updates it when its cadence is not kGradientStep.
  LagrangeMultiplier& multiplier() { return *multiplier_; }
  /// Fine-tuning (spec §5): actor, critics and log alpha from `teacher`, targets = the copied online critics; the
  /// multiplier and the optimiser states stay fresh; a teacher without a cost critic (SAC) leaves the student its own
  /// fresh cost critic. Same architecture required.
  void InitFromTeacher(SacLag& teacher);

  [[nodiscard]] double alpha() const { return alpha_; }
  [[nodiscard]] double beta() const { return config_.use_cost ? multiplier_->value() : 0.0; }
  [[nodiscard]] const SacLagConfig& config() const { return config_; }
  Mlp& actor() { return actor_; }
  Mlp& q1() { return q1_; }
  Mlp& q1_target() { return q1_target_; }
  Mlp& q2() { return q2_; }
  Mlp& qc() { return qc_; }

  /// Every tensor of the learner (networks, targets, scalars, optimiser states) for checkpoints.
  void Save(torch::serialize::OutputArchive& archive) const;
  void Load(torch::serialize::InputArchive& archive);

  /// The gradient buffers of the actor, the twin reward critics and the cost critic: after Update, the clipped
  /// gradients of its last step (for the engines' equivalence tests).
  [[nodiscard]] std::vector<torch::Tensor> Gradients() const;

 private:
  struct Native;  // the native engine's plans and buffers (sac_lag_native.cc)
  UpdateMetrics UpdateNative(const Batch& b);

  /// Step 0 of Update: the targets and rho (no gradient); fills the step's shaping and teacher metrics.
  UpdateTargets Targets(const Batch& b, const PolicyOutput& pi, double beta, UpdateMetrics& m);
  /// Step 3's loss: E_pi[alpha log pi - min Q (+ beta Q_c)], rho-weighted per state, / (1 + beta) if normalised.
  [[nodiscard]] torch::Tensor ActorLoss(const PolicyOutput& pi, const torch::Tensor& qmin, const torch::Tensor& qcs,
                                        const torch::Tensor& rho, double alpha, double beta) const;
  /// Step 5 (mode A): the cost estimate J_c of the batch, and the multiplier's update on it.
  void MultiplierStep(const Batch& b, const PolicyOutput& pi, const torch::Tensor& qcs, double beta, UpdateMetrics& m);
  torch::Tensor RewardTarget(const Batch& batch, const PolicyOutput& next);
  torch::Tensor CostTarget(const Batch& batch, const PolicyOutput& next);
  /// The cost critics' input: obs, with episodic_cost [obs, time].
  [[nodiscard]] torch::Tensor CostInput(const torch::Tensor& obs, const torch::Tensor& time) const;

  SacLagConfig config_;
  Mlp actor_, q1_, q2_, qc_, q1_target_, q2_target_, qc_target_;
  // Each network's parameters live in one flat buffer (twin critics and their targets share one); see flat_params.h.
  FlatParams flat_actor_, flat_q_, flat_qc_, flat_q_target_, flat_qc_target_;
  FlatAdam opt_actor_, opt_q_, opt_qc_;
  MlpTape tape_actor_, tape_q1_, tape_q2_, tape_qc_;  // of the training passes (hand_backward)
  torch::Tensor log_alpha_;
  std::unique_ptr<torch::optim::Adam> opt_alpha_;
  std::unique_ptr<LagrangeMultiplier> multiplier_;
  double alpha_ = 1.0, target_entropy_ = 0.0;
  double last_cost_estimate_ = 0.0;  // episodic_cost: J_c of the last batch that had rows with t = 0
  torch::Generator generator_;
  std::shared_ptr<Native> native_;  // with Engine::kNative, made at its first step (its type is the native TU's)
};

}  // namespace sratrl::rl
