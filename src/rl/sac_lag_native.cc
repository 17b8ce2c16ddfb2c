// SacLag's gradient step on the native engine (Engine::kNative, issue #29): the same six steps and terms as
// SacLag::Update in sac_lag.cc, the reference, but the networks run as oneDNN primitives (native_mlp.h) and the
// targets, losses and their gradients with respect to the networks' outputs are loops over the batch, so that no
// LibTorch operator is dispatched per term. The parameters, gradients, Adam states, target networks, temperature
// and multiplier are the reference's own (FlatParams buffers): checkpoints, resume and export are unchanged, and
// the clipping, Adam and Polyak updates run on them in fused loops (flat_params.h).
#include <algorithm>
#include <cmath>
#include <tuple>
#include <utility>
#include <vector>

#include "sratrl/rl/native_mlp.h"
#include "sratrl/rl/sac_lag.h"

namespace sratrl::rl {
namespace {

float* Floats(const torch::Tensor& t) { return t.data_ptr<float>(); }

// log_softmax of each row of `logits` [rows, A] into logp, and exp(logp) into p (spec §0.5 rule 2).
void LogSoftmax(const float* logits, std::int64_t rows, std::int64_t actions, float* logp, float* p) {
  for (std::int64_t i = 0; i < rows; ++i) {
    const float* z = logits + i * actions;
    const float top = *std::max_element(z, z + actions);
    float sum = 0;
    for (std::int64_t a = 0; a < actions; ++a) sum += std::exp(z[a] - top);
    const float log_sum = std::log(sum) + top;
    for (std::int64_t a = 0; a < actions; ++a) {
      logp[i * actions + a] = z[a] - log_sum;
      p[i * actions + a] = std::exp(logp[i * actions + a]);
    }
  }
}

// The minibatch's columns as rows of raw values (the contiguous tensors kept alive for the step).
struct Rows {
  explicit Rows(const Batch& b)
      : keep{b.obs.contiguous(),      b.next_obs.contiguous(), b.reward.contiguous(), b.cost.contiguous(),
             b.terminal.contiguous(), b.time.contiguous(),     b.source.contiguous(), b.teacher_logp.contiguous(),
             b.action.contiguous(),   b.proposal.contiguous()},
        obs(Floats(keep[0])),
        next_obs(Floats(keep[1])),
        reward(Floats(keep[2])),
        cost(Floats(keep[3])),
        terminal(Floats(keep[4])),
        time(Floats(keep[5])),
        source(Floats(keep[6])),
        teacher_logp(Floats(keep[7])),
        action(keep[8].data_ptr<std::int64_t>()),
        proposal(keep[9].data_ptr<std::int64_t>()),
        n(b.obs.size(0)) {}
  torch::Tensor keep[10];
  const float *obs, *next_obs, *reward, *cost, *terminal, *time, *source, *teacher_logp;
  const std::int64_t *action, *proposal;
  std::int64_t n;
};

// The reward critics' targets y = r [+ beta max(log pi_T, floor)] + gamma (1 - term) E_pi'[min Q' - alpha log pi']
// [clipped], as SacLag::RewardTarget; returns the mean shaping term (0 without shaping).
double RewardTargets(const SacLagConfig& c, const Rows& b, const float* q1n, const float* q2n, const float* next_p,
                     const float* next_logp, double alpha, double beta, float* y) {
  const std::int64_t A = c.num_actions;
  const auto gamma = static_cast<float>(c.gamma), alpha_f = static_cast<float>(alpha);
  const auto beta_f = static_cast<float>(beta), floor = static_cast<float>(c.logp_floor);
  const double horizon = 1 / (1 - c.gamma);
  const auto low = static_cast<float>((c.reward_min + (c.value_shaping ? beta * c.logp_floor : 0.0)) * horizon);
  const auto high = static_cast<float>((c.reward_max + alpha * std::log(static_cast<double>(A))) * horizon);
  double shaping = 0;
  for (std::int64_t i = 0; i < b.n; ++i) {
    float v = 0;
    for (std::int64_t k = i * A; k < (i + 1) * A; ++k)
      v += next_p[k] * (std::min(q1n[k], q2n[k]) - alpha_f * next_logp[k]);
    float yi = b.reward[i] + gamma * (1 - b.terminal[i]) * v;
    if (c.value_shaping) {
      const float term = beta_f * std::max(b.teacher_logp[i], floor);
      yi += term;
      shaping += term;
    }
    y[i] = c.clip_targets ? std::clamp(yi, low, high) : yi;
  }
  return shaping / static_cast<double>(b.n);
}

// The cost critic's inputs with the episodic horizon: [obs, t / T] and [next_obs, t / T + 1 / T].
void CostInputs(const SacLagConfig& c, const Rows& b, float* in, float* next_in) {
  const std::int64_t D = c.obs_dim, W = D + 1;
  const auto dt = static_cast<float>(1.0 / static_cast<double>(c.episode_steps));
  for (std::int64_t i = 0; i < b.n; ++i) {
    std::copy(b.obs + i * D, b.obs + (i + 1) * D, in + i * W);
    in[i * W + D] = b.time[i];
    std::copy(b.next_obs + i * D, b.next_obs + (i + 1) * D, next_in + i * W);
    next_in[i * W + D] = b.time[i] + dt;
  }
}

// The cost critic's targets, as SacLag::CostTarget: episodic, the undiscounted sum to the time limit (no bootstrap
// after a terminal step or from the last step before the limit); else discounted through it.
void CostTargets(const SacLagConfig& c, const Rows& b, const float* qcn, const float* next_p, float* yc) {
  const std::int64_t A = c.num_actions;
  const double dt = 1.0 / static_cast<double>(c.episode_steps);
  const auto high = static_cast<float>(c.episodic_cost ? c.cost_max * static_cast<double>(c.episode_steps)
                                                       : c.cost_max / (1 - c.gamma));
  for (std::int64_t i = 0; i < b.n; ++i) {
    float v = 0;
    for (std::int64_t k = i * A; k < (i + 1) * A; ++k) v += next_p[k] * qcn[k];
    float go_on = static_cast<float>(c.gamma) * (1 - b.terminal[i]);
    if (c.episodic_cost) {
      const float next_time = b.time[i] + static_cast<float>(dt);
      go_on = (1 - b.terminal[i]) * (next_time < 1 - 0.5 * dt ? 1.0f : 0.0f);
    }
    const float yci = b.cost[i] + go_on * v;
    yc[i] = c.clip_targets ? std::clamp(yci, 0.0f, high) : yci;
  }
}

// SRATRL's rho = clip(exp(log pi_S(a|s) - log pi_T(a|s)), rho_min, rho_max) on teacher rows, 1 elsewhere (all 1
// without CW or teacher rows); fills the step's teacher metrics.
void RhoWeights(const SacLagConfig& c, const Rows& b, const float* logp, float* rho, UpdateMetrics& m) {
  std::fill(rho, rho + b.n, 1.0f);
  if (!c.compat_weighting && !c.value_shaping && c.alpha_cql <= 0) return;
  double n_teacher = 0;
  for (std::int64_t i = 0; i < b.n; ++i) n_teacher += b.source[i];
  m.teacher_share = n_teacher / static_cast<double>(b.n);
  if (!c.compat_weighting || n_teacher <= 0) return;
  double sum = 0;
  for (std::int64_t i = 0; i < b.n; ++i) {
    const float ratio = std::exp(logp[i * c.num_actions + b.action[i]] - b.teacher_logp[i]);
    rho[i] =
        b.source[i] > 0.5f ? std::clamp(ratio, static_cast<float>(c.rho_min), static_cast<float>(c.rho_max)) : 1.0f;
    sum += rho[i] * b.source[i];
  }
  m.rho_teacher = sum / n_teacher;
}

// The twin reward critics' loss, sum of the (rho-)weighted mean squared TD errors, with EGPO-D's conservative term
// 0.5 L - alpha_cql mean[takeover (Q(s, a) - Q(s, a_S))], and its gradient with respect to each critic's outputs
// (d_q1, d_q2 overwritten). Returns {loss, mean Q1(s, a)}.
std::pair<double, double> RewardCriticLoss(const SacLagConfig& c, const Rows& b, const float* q1, const float* q2,
                                           const float* y, const float* rho, float* d_q1, float* d_q2) {
  const std::int64_t A = c.num_actions;
  const bool cql = c.alpha_cql > 0;
  const auto B = static_cast<float>(b.n);
  const float mse_scale = cql ? 0.5f : 1.0f, cql_w = static_cast<float>(c.alpha_cql);
  std::fill(d_q1, d_q1 + b.n * A, 0.0f);
  std::fill(d_q2, d_q2 + b.n * A, 0.0f);
  double se = 0, gap = 0, q_sum = 0;
  for (std::int64_t i = 0; i < b.n; ++i) {
    const std::int64_t k = i * A + b.action[i], kp = i * A + b.proposal[i];
    const float e1 = q1[k] - y[i], e2 = q2[k] - y[i];
    se += rho[i] * e1 * e1 + rho[i] * e2 * e2;
    q_sum += q1[k];
    d_q1[k] += mse_scale * 2 * rho[i] * e1 / B;
    d_q2[k] += mse_scale * 2 * rho[i] * e2 / B;
    if (cql) {
      gap += b.source[i] * ((q1[k] - q1[kp]) + (q2[k] - q2[kp]));
      const float g = cql_w * b.source[i] / B;
      d_q1[k] -= g;
      d_q2[k] -= g;
      d_q1[kp] += g;
      d_q2[kp] += g;
    }
  }
  const auto R = static_cast<double>(b.n);
  return {cql ? 0.5 * se / R - c.alpha_cql * gap / R : se / R, q_sum / R};
}

// The cost critic's (rho-weighted if rho_on_cost_critic) mean squared error and its gradient (d_qc overwritten).
double CostCriticLoss(const SacLagConfig& c, const Rows& b, const float* qc, const float* yc, const float* rho,
                      float* d_qc) {
  const std::int64_t A = c.num_actions;
  std::fill(d_qc, d_qc + b.n * A, 0.0f);
  double se = 0;
  for (std::int64_t i = 0; i < b.n; ++i) {
    const std::int64_t k = i * A + b.action[i];
    const float e = qc[k] - yc[i], w = c.rho_on_cost_critic ? rho[i] : 1.0f;
    se += w * e * e;
    d_qc[k] = 2 * w * e / static_cast<float>(b.n);
  }
  return se / static_cast<double>(b.n);
}

// The actor's loss, mean over states of rho E_pi[alpha log pi - min Q (+ beta Q_c)] (/ (1 + beta) if normalised),
// and its gradient with respect to the logits: p_j (g_j - E_pi g) per state, g the per-action term (the entropy's
// own derivative sums to zero).
double ActorLossAndGradient(const SacLagConfig& c, std::int64_t rows, const float* logp, const float* p,
                            const float* qmin, const float* qcs, const float* rho, double alpha, double beta,
                            float* d_logits) {
  const std::int64_t A = c.num_actions;
  const auto alpha_f = static_cast<float>(alpha), beta_f = static_cast<float>(beta);
  const float norm = c.normalize_actor ? 1.0f / (1.0f + beta_f) : 1.0f, B = static_cast<float>(rows);
  double loss = 0;
  for (std::int64_t i = 0; i < rows; ++i) {
    float f = 0;
    for (std::int64_t k = i * A; k < (i + 1) * A; ++k) {
      d_logits[k] = alpha_f * logp[k] - qmin[k] + (c.use_cost ? beta_f * qcs[k] : 0.0f);  // g, for now
      f += p[k] * d_logits[k];
    }
    loss += rho[i] * f;
    for (std::int64_t k = i * A; k < (i + 1) * A; ++k) d_logits[k] = norm * rho[i] / B * p[k] * (d_logits[k] - f);
  }
  return norm * loss / static_cast<double>(rows);
}

// The batch's estimate of the expected cost for mode A, as SacLag::MultiplierStep: E_pi Q_c over the episodes'
// first states (episodic; none: no estimate), over the student's rows (student_rows_estimate, when it has any), or
// over all rows. {estimate, whether the batch estimated it}.
std::pair<double, bool> CostEstimate(const SacLagConfig& c, const Rows& b, const float* p, const float* qcs) {
  double all = 0, first = 0, student = 0;
  std::int64_t n_first = 0, n_student = 0;
  const double first_time = 0.5 / static_cast<double>(c.episode_steps);
  for (std::int64_t i = 0; i < b.n; ++i) {
    float per_row = 0;
    for (std::int64_t k = i * c.num_actions; k < (i + 1) * c.num_actions; ++k) per_row += p[k] * qcs[k];
    all += per_row;
    if (b.time[i] < first_time) {
      first += per_row;
      ++n_first;
    }
    if (b.source[i] < 0.5f) {
      student += per_row;
      ++n_student;
    }
  }
  if (c.episodic_cost) return {n_first > 0 ? first / static_cast<double>(n_first) : 0.0, n_first > 0};
  if (c.student_rows_estimate && n_student > 0) return {student / static_cast<double>(n_student), true};
  return {all / static_cast<double>(b.n), true};
}

}  // namespace

// One plan per network pass of a step (each keeps its pass's activations), the cost critics' inputs and the
// per-row and per-action buffers.
struct SacLag::Native {
  explicit Native(const SacLagConfig& c)
      : actor(NetworkShape(c, Network::kActor)),
        actor_next(NetworkShape(c, Network::kActor)),
        q1(NetworkShape(c, Network::kRewardCritic)),
        q2(NetworkShape(c, Network::kRewardCritic)),
        q1_target(NetworkShape(c, Network::kRewardCritic)),
        q2_target(NetworkShape(c, Network::kRewardCritic)),
        qc(NetworkShape(c, Network::kCostCritic)),
        qc_target(NetworkShape(c, Network::kCostCritic)) {}

  void Resize(std::int64_t rows, std::int64_t obs_dim, std::int64_t actions) {
    const auto ra = static_cast<std::size_t>(rows * actions), r = static_cast<std::size_t>(rows);
    const auto cost_width = static_cast<std::size_t>(obs_dim + 1);
    for (native::AlignedFloats* v : {&logp, &p, &next_logp, &next_p, &qmin, &qcs, &d_q1, &d_q2, &d_qc, &d_logits}) {
      v->assign(ra, 0.0f);
    }
    for (native::AlignedFloats* v : {&y, &yc, &rho}) v->assign(r, 1.0f);
    cost_in.assign(r * cost_width, 0.0f);
    cost_next_in.assign(r * cost_width, 0.0f);
  }

  native::Mlp actor, actor_next, q1, q2, q1_target, q2_target, qc, qc_target;
  native::AlignedFloats logp, p, next_logp, next_p, qmin, qcs, d_q1, d_q2, d_qc, d_logits, y, yc, rho;
  native::AlignedFloats cost_in, cost_next_in;  // [obs, t / T] rows of the episodic cost critic
};

std::vector<torch::Tensor> SacLag::Gradients() const {
  return {flat_actor_.GradOf(0).clone(), flat_q_.GradOf(0).clone(), flat_q_.GradOf(1).clone(),
          flat_qc_.GradOf(0).clone()};
}

UpdateMetrics SacLag::UpdateNative(const Batch& batch) {
  const SacLagConfig& c = config_;
  const Rows b(batch);
  const std::int64_t rows = b.n, A = c.num_actions;
  if (!native_) native_ = std::make_shared<Native>(c);
  Native& n = *native_;
  if (static_cast<std::int64_t>(n.y.size()) != rows) n.Resize(rows, c.obs_dim, A);
  const float *pa = Floats(flat_actor_.data()), *pq1 = Floats(flat_q_.DataOf(0)), *pq2 = Floats(flat_q_.DataOf(1));
  const float* pqc = c.use_cost ? Floats(flat_qc_.data()) : nullptr;
  UpdateMetrics m;
  const double alpha = alpha_, beta = this->beta();  // before this step's updates (spec §1.5, §6.6)
  // 0. The actor's training pass on s (its log pi also gives rho), the targets from s' (no gradient).
  LogSoftmax(n.actor.Forward(pa, b.obs, rows), rows, A, n.logp.data(), n.p.data());
  LogSoftmax(n.actor_next.Forward(pa, b.next_obs, rows), rows, A, n.next_logp.data(), n.next_p.data());
  m.shaping = RewardTargets(c, b, n.q1_target.Forward(Floats(flat_q_target_.DataOf(0)), b.next_obs, rows),
                            n.q2_target.Forward(Floats(flat_q_target_.DataOf(1)), b.next_obs, rows), n.next_p.data(),
                            n.next_logp.data(), alpha, beta, n.y.data());
  const float* cost_obs = b.obs;  // the cost critic's input rows
  if (c.use_cost) {
    if (c.episodic_cost) CostInputs(c, b, n.cost_in.data(), n.cost_next_in.data());
    cost_obs = c.episodic_cost ? n.cost_in.data() : b.obs;
    const float* next = c.episodic_cost ? n.cost_next_in.data() : b.next_obs;
    CostTargets(c, b, n.qc_target.Forward(Floats(flat_qc_target_.data()), next, rows), n.next_p.data(), n.yc.data());
  }
  RhoWeights(c, b, n.logp.data(), n.rho.data(), m);
  // 1. Reward critics; 2. cost critic: losses, their gradients, the networks' backward, clip, Adam.
  std::tie(m.loss_q, m.q_mean) = RewardCriticLoss(c, b, n.q1.Forward(pq1, b.obs, rows), n.q2.Forward(pq2, b.obs, rows),
                                                  n.y.data(), n.rho.data(), n.d_q1.data(), n.d_q2.data());
  n.q1.Backward(pq1, n.d_q1.data(), Floats(flat_q_.GradOf(0)));
  n.q2.Backward(pq2, n.d_q2.data(), Floats(flat_q_.GradOf(1)));
  if (c.grad_clip > 0) {
    flat_q_.ClipGradNorm(0, c.grad_clip, /*fused=*/true);
    flat_q_.ClipGradNorm(1, c.grad_clip, true);
  }
  opt_q_.Step(/*fused=*/true);
  if (c.use_cost) {
    m.loss_qc = CostCriticLoss(c, b, n.qc.Forward(pqc, cost_obs, rows), n.yc.data(), n.rho.data(), n.d_qc.data());
    n.qc.Backward(pqc, n.d_qc.data(), Floats(flat_qc_.grad()));
    if (c.grad_clip > 0) flat_qc_.ClipGradNorm(0, c.grad_clip, true);
    opt_qc_.Step(true);
  }
  // 3. Actor, against the updated critics.
  const float* q1 = n.q1.Forward(pq1, b.obs, rows);
  std::copy(q1, q1 + rows * A, n.qmin.begin());
  const float* q2 = n.q2.Forward(pq2, b.obs, rows);
  for (std::int64_t k = 0; k < rows * A; ++k) n.qmin[k] = std::min(n.qmin[k], q2[k]);
  if (c.use_cost) {
    const float* qc = n.qc.Forward(pqc, cost_obs, rows);
    std::copy(qc, qc + rows * A, n.qcs.begin());
  }
  m.loss_pi = ActorLossAndGradient(c, rows, n.logp.data(), n.p.data(), n.qmin.data(), n.qcs.data(), n.rho.data(), alpha,
                                   beta, n.d_logits.data());
  n.actor.Backward(pa, n.d_logits.data(), Floats(flat_actor_.grad()));
  if (c.grad_clip > 0) flat_actor_.ClipGradNorm(0, c.grad_clip, true);
  opt_actor_.Step(true);
  // 4. Temperature: log alpha falls when the entropy is above the target (LibTorch's Adam on the one scalar).
  double entropy = 0;
  for (std::int64_t k = 0; k < rows * A; ++k) entropy -= n.p[k] * n.logp[k];
  m.entropy = entropy / static_cast<double>(rows);
  {
    torch::NoGradGuard no_grad;
    m.loss_alpha = log_alpha_.item<double>() * (m.entropy - target_entropy_);
    log_alpha_.mutable_grad() = torch::full({1}, m.entropy - target_entropy_, torch::kFloat32);
  }
  opt_alpha_->step();
  alpha_ = log_alpha_.exp().item<double>();
  // 5. Multiplier (mode A): beta rises when the policy's cost-to-go estimate exceeds the budget.
  if (c.use_cost) {
    const auto [estimate, estimated] = CostEstimate(c, b, n.p.data(), n.qcs.data());
    if (estimated && c.episodic_cost) last_cost_estimate_ = estimate;
    m.cost_estimate = c.episodic_cost ? last_cost_estimate_ : estimate;
    if (estimated && multiplier_->config().cadence == LagrangeCadence::kGradientStep) {
      m.loss_zeta = beta * (multiplier_->config().limit - m.cost_estimate);
      multiplier_->Update(m.cost_estimate);
    }
  }
  // 6. Targets.
  PolyakUpdate(flat_q_target_, flat_q_, c.polyak, /*fused=*/true);
  if (c.use_cost) PolyakUpdate(flat_qc_target_, flat_qc_, c.polyak, true);
  m.alpha = alpha_;
  m.beta = this->beta();
  return m;
}

}  // namespace sratrl::rl
