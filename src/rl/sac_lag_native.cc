// SacLag's gradient step on the native engine (Engine::kNative, issue #29): the same six steps and terms as
// SacLag::Update in sac_lag.cc, the reference, but the networks run as oneDNN primitives (native_mlp.h) and the
// targets, losses and their gradients with respect to the networks' outputs are loops over the batch, so that no
// LibTorch operator is dispatched per term. The parameters, gradients, Adam states, target networks, temperature
// and multiplier are the reference's own (FlatParams buffers): checkpoints, resume and export are unchanged, and
// the clipping, Adam and Polyak updates run on them in fused loops (flat_params.h).
#include <algorithm>
#include <cmath>
#include <vector>

#include "sratrl/rl/native_mlp.h"
#include "sratrl/rl/sac_lag.h"

namespace sratrl::rl {
namespace {

native::MlpShape Shape(const SacLagConfig& c, bool critic, bool cost) {
  return {.in = c.obs_dim + (cost && c.episodic_cost ? 1 : 0),
          .out = c.num_actions,
          .hidden = c.hidden,
          .layer_norm = critic && c.critic_layer_norm,
          .bf16 = c.precision == Precision::kBf16};
}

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

}  // namespace

// One plan per network pass of a step (each keeps its pass's activations), the cost critics' inputs and the
// per-row and per-action buffers.
struct SacLag::Native {
  explicit Native(const SacLagConfig& c)
      : actor(Shape(c, false, false)),
        actor_next(Shape(c, false, false)),
        q1(Shape(c, true, false)),
        q2(Shape(c, true, false)),
        q1_target(Shape(c, true, false)),
        q2_target(Shape(c, true, false)),
        qc(Shape(c, true, true)),
        qc_target(Shape(c, true, true)) {}

  void Resize(std::int64_t rows, std::int64_t obs_dim, std::int64_t actions) {
    const auto ra = static_cast<std::size_t>(rows * actions), r = static_cast<std::size_t>(rows);
    const auto cost_width = static_cast<std::size_t>(obs_dim + 1);
    for (native::AlignedFloats* v : {&logp, &p, &next_logp, &next_p, &qmin, &qcs, &d_q1, &d_q2, &d_qc, &d_logits}) {
      v->assign(ra, 0.0f);
    }
    for (native::AlignedFloats* v : {&y, &yc, &rho}) v->assign(r, 1.0f);
    g.assign(static_cast<std::size_t>(actions), 0.0f);
    cost_in.assign(r * cost_width, 0.0f);
    cost_next_in.assign(r * cost_width, 0.0f);
  }

  native::Mlp actor, actor_next, q1, q2, q1_target, q2_target, qc, qc_target;
  native::AlignedFloats logp, p, next_logp, next_p, qmin, qcs, d_q1, d_q2, d_qc, d_logits, y, yc, rho, g;
  native::AlignedFloats cost_in, cost_next_in;  // [obs, t / T] rows of the episodic cost critic
};

std::vector<torch::Tensor> SacLag::Gradients() const {
  return {flat_actor_.GradOf(0).clone(), flat_q_.GradOf(0).clone(), flat_q_.GradOf(1).clone(),
          flat_qc_.GradOf(0).clone()};
}

UpdateMetrics SacLag::UpdateNative(const Batch& batch) {
  const SacLagConfig& c = config_;
  const std::int64_t rows = batch.obs.size(0), A = c.num_actions, D = c.obs_dim;
  if (!native_) native_ = std::make_shared<Native>(c);
  Native& n = *native_;
  if (static_cast<std::int64_t>(n.y.size()) != rows) n.Resize(rows, D, A);
  const torch::Tensor obs_t = batch.obs.contiguous(), next_obs_t = batch.next_obs.contiguous();
  const torch::Tensor action_t = batch.action.contiguous(), proposal_t = batch.proposal.contiguous();
  const float *obs = Floats(obs_t), *next_obs = Floats(next_obs_t);
  const std::int64_t* action = action_t.data_ptr<std::int64_t>();
  const std::int64_t* proposal = proposal_t.data_ptr<std::int64_t>();
  const torch::Tensor reward_t = batch.reward.contiguous(), cost_t = batch.cost.contiguous();
  const torch::Tensor terminal_t = batch.terminal.contiguous(), time_t = batch.time.contiguous();
  const torch::Tensor source_t = batch.source.contiguous(), tlogp_t = batch.teacher_logp.contiguous();
  const float *reward = Floats(reward_t), *cost = Floats(cost_t), *terminal = Floats(terminal_t);
  const float *time = Floats(time_t), *source = Floats(source_t), *tlogp = Floats(tlogp_t);
  const float *pa = Floats(flat_actor_.data()), *pq1 = Floats(flat_q_.DataOf(0)), *pq2 = Floats(flat_q_.DataOf(1));
  const float *pq1t = Floats(flat_q_target_.DataOf(0)), *pq2t = Floats(flat_q_target_.DataOf(1));
  const float *pqc = c.use_cost ? Floats(flat_qc_.data()) : nullptr;
  const float *pqct = c.use_cost ? Floats(flat_qc_target_.data()) : nullptr;
  const auto B = static_cast<float>(rows);
  const auto R = static_cast<double>(rows);
  UpdateMetrics m;
  const double alpha = alpha_, beta = this->beta();  // before this step's updates (spec §1.5, §6.6)
  const auto alpha_f = static_cast<float>(alpha), beta_f = static_cast<float>(beta);

  // 0. The actor's training pass on s (its log pi also gives rho), the targets from s' (no gradient).
  LogSoftmax(n.actor.Forward(pa, obs, rows), rows, A, n.logp.data(), n.p.data());
  LogSoftmax(n.actor_next.Forward(pa, next_obs, rows), rows, A, n.next_logp.data(), n.next_p.data());
  const float* q1n = n.q1_target.Forward(pq1t, next_obs, rows);
  const float* q2n = n.q2_target.Forward(pq2t, next_obs, rows);
  const auto gamma = static_cast<float>(c.gamma);
  double shaping_sum = 0;
  for (std::int64_t i = 0; i < rows; ++i) {
    float v = 0;
    for (std::int64_t a = 0; a < A; ++a) {
      const std::int64_t k = i * A + a;
      v += n.next_p[k] * (std::min(q1n[k], q2n[k]) - alpha_f * n.next_logp[k]);
    }
    float yi = reward[i] + gamma * (1 - terminal[i]) * v;
    if (c.value_shaping) {
      const float s = beta_f * std::max(tlogp[i], static_cast<float>(c.logp_floor));
      yi += s;
      shaping_sum += s;
    }
    if (c.clip_targets) {
      const double horizon = 1 / (1 - c.gamma);
      const double shaping_min = c.value_shaping ? beta * c.logp_floor : 0.0;
      const double entropy_max = alpha * std::log(static_cast<double>(A));
      yi = std::clamp(yi, static_cast<float>((c.reward_min + shaping_min) * horizon),
                      static_cast<float>((c.reward_max + entropy_max) * horizon));
    }
    n.y[i] = yi;
  }
  if (c.value_shaping) m.shaping = shaping_sum / R;
  const float* cost_obs = obs;  // the cost critic's input rows
  if (c.use_cost) {
    const float* cost_next_obs = next_obs;
    const double dt = 1.0 / static_cast<double>(c.episode_steps);
    if (c.episodic_cost) {
      const std::int64_t W = D + 1;
      for (std::int64_t i = 0; i < rows; ++i) {
        std::copy(obs + i * D, obs + (i + 1) * D, n.cost_in.begin() + i * W);
        n.cost_in[i * W + D] = time[i];
        std::copy(next_obs + i * D, next_obs + (i + 1) * D, n.cost_next_in.begin() + i * W);
        n.cost_next_in[i * W + D] = time[i] + static_cast<float>(dt);
      }
      cost_obs = n.cost_in.data();
      cost_next_obs = n.cost_next_in.data();
    }
    const float* qcn = n.qc_target.Forward(pqct, cost_next_obs, rows);
    for (std::int64_t i = 0; i < rows; ++i) {
      float v = 0;
      for (std::int64_t a = 0; a < A; ++a) v += n.next_p[i * A + a] * qcn[i * A + a];
      float yci = 0;
      if (c.episodic_cost) {
        // Undiscounted T-step sum: no bootstrap after a terminal step or from the last step before the time limit.
        const float next_time = time[i] + static_cast<float>(dt);
        const float go_on = (1 - terminal[i]) * (next_time < 1 - 0.5 * dt ? 1.0f : 0.0f);
        yci = cost[i] + go_on * v;
        if (c.clip_targets) yci = std::clamp(yci, 0.0f, static_cast<float>(c.cost_max * static_cast<double>(c.episode_steps)));
      } else {
        yci = cost[i] + gamma * (1 - terminal[i]) * v;
        if (c.clip_targets) yci = std::clamp(yci, 0.0f, static_cast<float>(c.cost_max / (1 - c.gamma)));
      }
      n.yc[i] = yci;
    }
  }
  bool weighted = false;  // rho != 1 somewhere
  if (c.compat_weighting || c.value_shaping || c.alpha_cql > 0) {
    double n_teacher = 0;
    for (std::int64_t i = 0; i < rows; ++i) n_teacher += source[i];
    m.teacher_share = n_teacher / static_cast<double>(rows);
    if (c.compat_weighting && n_teacher > 0) {
      // The current student before this step's actor update (spec §6.7 step 2).
      weighted = true;
      double rho_sum = 0;
      for (std::int64_t i = 0; i < rows; ++i) {
        const float ratio = std::clamp(std::exp(n.logp[i * A + action[i]] - tlogp[i]), static_cast<float>(c.rho_min),
                                       static_cast<float>(c.rho_max));
        n.rho[i] = source[i] > 0.5f ? ratio : 1.0f;
        rho_sum += n.rho[i] * source[i];
      }
      m.rho_teacher = rho_sum / n_teacher;
    }
  }
  if (!weighted) std::fill(n.rho.begin(), n.rho.end(), 1.0f);

  // 1. Reward critics: (rho-weighted) squared TD errors, EGPO-D's conservative term on takeover rows; the loss's
  // gradient with respect to each critic's outputs, then the networks' backward.
  {
    const float* q1 = n.q1.Forward(pq1, obs, rows);
    const float* q2 = n.q2.Forward(pq2, obs, rows);
    const bool cql = c.alpha_cql > 0;
    const float mse_scale = cql ? 0.5f : 1.0f, cql_w = static_cast<float>(c.alpha_cql);
    std::fill(n.d_q1.begin(), n.d_q1.end(), 0.0f);
    std::fill(n.d_q2.begin(), n.d_q2.end(), 0.0f);
    double se1 = 0, se2 = 0, gap = 0, q_sum = 0;
    for (std::int64_t i = 0; i < rows; ++i) {
      const std::int64_t k = i * A + action[i], kp = i * A + proposal[i];
      const float e1 = q1[k] - n.y[i], e2 = q2[k] - n.y[i];
      se1 += n.rho[i] * e1 * e1;
      se2 += n.rho[i] * e2 * e2;
      q_sum += q1[k];
      n.d_q1[k] += mse_scale * 2 * n.rho[i] * e1 / B;
      n.d_q2[k] += mse_scale * 2 * n.rho[i] * e2 / B;
      if (cql) {
        gap += source[i] * ((q1[k] - q1[kp]) + (q2[k] - q2[kp]));
        const float g = cql_w * source[i] / B;
        n.d_q1[k] -= g;
        n.d_q2[k] -= g;
        n.d_q1[kp] += g;
        n.d_q2[kp] += g;
      }
    }
    double loss_q = (se1 + se2) / R;
    if (cql) loss_q = 0.5 * loss_q - c.alpha_cql * gap / R;
    n.q1.Backward(pq1, n.d_q1.data(), Floats(flat_q_.GradOf(0)));
    n.q2.Backward(pq2, n.d_q2.data(), Floats(flat_q_.GradOf(1)));
    if (c.grad_clip > 0) {
      flat_q_.ClipGradNorm(0, c.grad_clip, /*fused=*/true);
      flat_q_.ClipGradNorm(1, c.grad_clip, true);
    }
    opt_q_.Step(/*fused=*/true);
    m.loss_q = loss_q;
    m.q_mean = q_sum / R;
  }
  // 2. Cost critic.
  if (c.use_cost) {
    const float* qc = n.qc.Forward(pqc, cost_obs, rows);
    const bool w = c.rho_on_cost_critic;
    std::fill(n.d_qc.begin(), n.d_qc.end(), 0.0f);
    double se = 0;
    for (std::int64_t i = 0; i < rows; ++i) {
      const std::int64_t k = i * A + action[i];
      const float e = qc[k] - n.yc[i], wi = w ? n.rho[i] : 1.0f;
      se += wi * e * e;
      n.d_qc[k] = 2 * wi * e / B;
    }
    n.qc.Backward(pqc, n.d_qc.data(), Floats(flat_qc_.grad()));
    if (c.grad_clip > 0) flat_qc_.ClipGradNorm(0, c.grad_clip, true);
    opt_qc_.Step(true);
    m.loss_qc = se / R;
  }
  // 3. Actor against the updated critics: per state E_pi[alpha log pi - min Q (+ beta Q_c)], rho-weighted; the
  // gradient with respect to the logits is p_j (g_j - E_pi g) per state (the entropy's own term sums to zero).
  {
    const float* q1 = n.q1.Forward(pq1, obs, rows);
    std::copy(q1, q1 + rows * A, n.qmin.begin());
    const float* q2 = n.q2.Forward(pq2, obs, rows);
    for (std::int64_t k = 0; k < rows * A; ++k) n.qmin[k] = std::min(n.qmin[k], q2[k]);
    if (c.use_cost) {
      const float* qc = n.qc.Forward(pqc, cost_obs, rows);
      std::copy(qc, qc + rows * A, n.qcs.begin());
    }
    const float norm = c.normalize_actor ? 1.0f / (1.0f + beta_f) : 1.0f;
    double loss = 0;
    for (std::int64_t i = 0; i < rows; ++i) {
      float f = 0;
      native::AlignedFloats& g = n.g;  // the per-action terms of this state
      for (std::int64_t a = 0; a < A; ++a) {
        const std::int64_t k = i * A + a;
        g[static_cast<std::size_t>(a)] = alpha_f * n.logp[k] - n.qmin[k] + (c.use_cost ? beta_f * n.qcs[k] : 0.0f);
        f += n.p[k] * g[static_cast<std::size_t>(a)];
      }
      loss += n.rho[i] * f;
      for (std::int64_t a = 0; a < A; ++a) {
        const std::int64_t k = i * A + a;
        n.d_logits[k] = norm * n.rho[i] / B * n.p[k] * (g[static_cast<std::size_t>(a)] - f);
      }
    }
    n.actor.Backward(pa, n.d_logits.data(), Floats(flat_actor_.grad()));
    if (c.grad_clip > 0) flat_actor_.ClipGradNorm(0, c.grad_clip, true);
    opt_actor_.Step(true);
    m.loss_pi = norm * loss / R;
  }
  // 4. Temperature: log alpha falls when the entropy is above the target (torch Adam on the one scalar).
  double entropy = 0;
  for (std::int64_t k = 0; k < rows * A; ++k) entropy -= n.p[k] * n.logp[k];
  entropy /= R;
  {
    torch::NoGradGuard no_grad;
    m.loss_alpha = log_alpha_.item<double>() * (entropy - target_entropy_);
    log_alpha_.mutable_grad() = torch::full({1}, entropy - target_entropy_, torch::kFloat32);
  }
  opt_alpha_->step();
  alpha_ = log_alpha_.exp().item<double>();
  m.entropy = entropy;
  // 5. Multiplier (mode A) from the policy's cost-to-go, as MultiplierStep.
  if (c.use_cost) {
    double all = 0, first_sum = 0, student_sum = 0;
    std::int64_t n_first = 0, n_student = 0;
    const double first_time = 0.5 / static_cast<double>(c.episode_steps);
    for (std::int64_t i = 0; i < rows; ++i) {
      float per_row = 0;
      for (std::int64_t a = 0; a < A; ++a) per_row += n.p[i * A + a] * n.qcs[i * A + a];
      all += per_row;
      if (time[i] < first_time) {
        first_sum += per_row;
        ++n_first;
      }
      if (source[i] < 0.5f) {
        student_sum += per_row;
        ++n_student;
      }
    }
    m.cost_estimate = all / R;
    bool estimated = true;
    if (c.episodic_cost) {
      estimated = n_first > 0;
      if (estimated) last_cost_estimate_ = first_sum / static_cast<double>(n_first);
      m.cost_estimate = last_cost_estimate_;
    } else if (c.student_rows_estimate && n_student > 0) {
      m.cost_estimate = student_sum / static_cast<double>(n_student);
    }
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
