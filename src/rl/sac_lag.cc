#include "sratrl/rl/sac_lag.h"

#include <ATen/Parallel.h>

#include <cmath>
#include <exception>
#include <functional>
#include <future>

#include "checkpoint_io.h"

namespace sratrl::rl {
namespace {

torch::optim::AdamOptions AdamOpts(double lr, double eps) { return torch::optim::AdamOptions(lr).eps(eps); }

void Step(torch::optim::Optimizer& opt, const torch::Tensor& loss) {
  opt.zero_grad();
  loss.backward();
  opt.step();
}

// One network's training pass. By hand, the network runs on its tape and its output is an autograd leaf: the loss's
// graph starts there, and Backward carries the gradient on through the network; otherwise autograd runs through the
// whole network (the reference).
struct TrainPass {
  TrainPass(Mlp& network, MlpTape& its_tape, const torch::Tensor& x, bool hand)
      : net(network),
        tape(its_tape),
        by_hand(hand),
        out(hand ? network->ForwardTape(x, its_tape).requires_grad_() : network->forward(x)) {}
  Mlp& net;
  MlpTape& tape;
  bool by_hand;
  torch::Tensor out;
};

// The gradient of `loss` into the networks' .grad (all of params' networks, each trained by one pass), each
// network's gradient norm clipped, Adam.
void Step(FlatParams& params, FlatAdam& opt, const torch::Tensor& loss, const std::vector<TrainPass*>& passes,
          double clip) {
  if (passes.front()->by_hand) {
    std::vector<torch::Tensor> outs;
    for (const TrainPass* p : passes) outs.push_back(p->out);
    const std::vector<torch::Tensor> grads = torch::autograd::grad({loss}, outs);
    for (std::size_t k = 0; k < passes.size(); ++k) passes[k]->net->Backward(passes[k]->tape, grads[k]);
  } else {
    params.ZeroGrad();
    loss.backward();
  }
  if (clip > 0) {
    for (std::size_t k = 0; k < passes.size(); ++k) params.ClipGradNorm(k, clip);
  }
  opt.Step();
}

std::vector<torch::nn::Module*> Frozen(std::vector<torch::nn::Module*> modules) {
  for (torch::nn::Module* m : modules) Freeze(*m);
  return modules;
}

// The LibTorch module of one of the networks (NetworkShape).
Mlp Module(const SacLagConfig& c, Network which) {
  const native::MlpShape s = NetworkShape(c, which);
  return Mlp(s.in, s.out, s.hidden, /*tanh=*/false, s.layer_norm);
}

// Runs `side` on LibTorch's inter-op pool (whose threads run one intra-op thread each, as the caller under
// set_num_threads(1)) while `main` runs on this thread; returns when both are done, rethrowing either's exception.
// Each task is the same sequence of single-threaded kernels as in serial order, so the results are bit-identical.
void RunConcurrently(const std::function<void()>& main, const std::function<void()>& side) {
  std::promise<void> done;
  std::future<void> side_done = done.get_future();
  at::launch([&] {
    try {
      side();
      done.set_value();
    } catch (...) {
      done.set_exception(std::current_exception());
    }
  });
  std::exception_ptr main_error;
  try {
    main();
  } catch (...) {
    main_error = std::current_exception();
  }
  side_done.wait();  // `side` refers to this frame: never leave before it ends
  if (main_error) std::rethrow_exception(main_error);
  side_done.get();
}

torch::Tensor PickAction(const torch::Tensor& q, const torch::Tensor& action) {
  return q.gather(1, action.view({-1, 1})).squeeze(1);
}

}  // namespace

native::MlpShape NetworkShape(const SacLagConfig& c, Network which) {
  const bool critic = which != Network::kActor;
  return {.in = c.obs_dim + (which == Network::kCostCritic && c.episodic_cost ? 1 : 0),
          .out = c.num_actions,
          .hidden = c.hidden,
          .layer_norm = critic && c.critic_layer_norm,
          .bf16 = c.precision == Precision::kBf16};
}

double SacLagConfig::QBudget() const {
  return episodic_cost ? cost_limit : (cost_limit / static_cast<double>(episode_steps)) / (1 - gamma);
}

const char* LagrangeModeName(LagrangeMode m) {
  switch (m) {
    case LagrangeMode::kQBudget: return "q_budget";
    case LagrangeMode::kEpisode: return "episode";
    case LagrangeMode::kExternal: return "external";
  }
  return "?";
}

LagrangeMode ParseLagrangeMode(const std::string& name) {
  for (const LagrangeMode m : {LagrangeMode::kQBudget, LagrangeMode::kEpisode, LagrangeMode::kExternal}) {
    if (name == LagrangeModeName(m)) return m;
  }
  throw InputError("unknown Lagrange mode '" + name + "' (q_budget, episode or external)");
}

const char* EngineName(Engine e) { return e == Engine::kNative ? "native" : "torch"; }

Engine ParseEngine(const std::string& name) {
  if (name == "torch") return Engine::kTorch;
  if (name == "native") return Engine::kNative;
  throw InputError("unknown engine '" + name + "' (torch or native)");
}

LagrangeConfig SacLagConfig::Multiplier() const {
  if (lagrange_mode == LagrangeMode::kExternal) return multiplier;
  LagrangeConfig m;
  m.adam_eps = adam_eps;
  if (lagrange_mode == LagrangeMode::kQBudget) {
    m.rule = LagrangeRule::kSoftplusAdam;
    m.cadence = LagrangeCadence::kGradientStep;
    m.limit = QBudget();
    m.init = init_zeta;
    m.lr = lr_beta;
    m.max_step = lr_beta;
    m.adam_eps = dual_adam_eps;
    m.min_value = beta_min;
  } else {
    m.rule = LagrangeRule::kProjectedAdam;
    m.cadence = LagrangeCadence::kUpdatePhase;
    m.limit = cost_limit;
    m.init = lambda_init;
    m.lr = lambda_lr;
    m.max_step = lambda_lr;
    m.episode_window = 10;  // OmniSafe's window_lens
  }
  return m;
}

SacLag::SacLag(const SacLagConfig& config, std::uint64_t seed)
    // Seed LibTorch first: the default Linear initialisation of the members below draws from its generator.
    : config_((torch::manual_seed(seed), config)),
      actor_(Module(config, Network::kActor)),
      q1_(Module(config, Network::kRewardCritic)),
      q2_(Module(config, Network::kRewardCritic)),
      qc_(Module(config, Network::kCostCritic)),
      q1_target_(Module(config, Network::kRewardCritic)),
      q2_target_(Module(config, Network::kRewardCritic)),
      qc_target_(Module(config, Network::kCostCritic)),
      flat_actor_({actor_.ptr().get()}),
      flat_q_({q1_.ptr().get(), q2_.ptr().get()}),
      flat_qc_({qc_.ptr().get()}),
      flat_q_target_(Frozen({q1_target_.ptr().get(), q2_target_.ptr().get()})),
      flat_qc_target_(Frozen({qc_target_.ptr().get()})),
      opt_actor_(flat_actor_, config.lr_actor, config.adam_eps),
      opt_q_(flat_q_, config.lr_critic, config.adam_eps),
      opt_qc_(flat_qc_, config.lr_cost_critic, config.adam_eps),
      generator_(torch::make_generator<torch::CPUGeneratorImpl>(seed)) {
  HardCopy(*q1_target_, *q1_);
  HardCopy(*q2_target_, *q2_);
  HardCopy(*qc_target_, *qc_);
  for (Mlp* m : {&actor_, &q1_, &q2_, &qc_, &q1_target_, &q2_target_, &qc_target_}) {
    (*m)->set_precision(config.precision);
  }
  log_alpha_ = torch::full({1}, config.init_log_alpha, torch::requires_grad());
  opt_alpha_ = std::make_unique<torch::optim::Adam>(std::vector<torch::Tensor>{log_alpha_},
                                                    AdamOpts(config.lr_alpha, config.adam_eps));
  multiplier_ = MakeLagrangeMultiplier(config.Multiplier());
  alpha_ = std::exp(config.init_log_alpha);
  target_entropy_ = config.target_entropy_scale * std::log(static_cast<double>(config.num_actions));
}

torch::Tensor CompatibilityWeights(const torch::Tensor& logp_student, const torch::Tensor& logp_teacher,
                                   const torch::Tensor& from_teacher, double rho_min, double rho_max) {
  torch::NoGradGuard no_grad;
  const torch::Tensor ratio = (logp_student - logp_teacher).exp().clamp(rho_min, rho_max);
  return torch::where(from_teacher > 0.5, ratio, torch::ones_like(ratio));
}

torch::Tensor SacLag::RewardTarget(const Batch& b, const PolicyOutput& next) {
  torch::NoGradGuard no_grad;
  const torch::Tensor qmin_next = torch::min(q1_target_->forward(b.next_obs), q2_target_->forward(b.next_obs));
  const torch::Tensor v_next = (next.probs * (qmin_next - alpha_ * next.log_probs)).sum(-1);
  torch::Tensor y = b.reward + config_.gamma * (1 - b.terminal) * v_next;
  if (config_.value_shaping) y = y + beta() * b.teacher_logp.clamp_min(config_.logp_floor);
  if (config_.clip_targets) {
    const double horizon = 1 / (1 - config_.gamma);
    const double shaping_min = config_.value_shaping ? beta() * config_.logp_floor : 0.0;
    const double entropy_max = alpha_ * std::log(static_cast<double>(config_.num_actions));
    y = y.clamp((config_.reward_min + shaping_min) * horizon, (config_.reward_max + entropy_max) * horizon);
  }
  return y;
}

torch::Tensor SacLag::CostInput(const torch::Tensor& obs, const torch::Tensor& time) const {
  return config_.episodic_cost ? torch::cat({obs, time.unsqueeze(1)}, 1) : obs;
}

torch::Tensor SacLag::CostTarget(const Batch& b, const PolicyOutput& next) {
  torch::NoGradGuard no_grad;
  if (config_.episodic_cost) {
    // Undiscounted T-step sum: no bootstrap after a terminal step or from the last step before the time limit.
    const double dt = 1.0 / static_cast<double>(config_.episode_steps);
    const torch::Tensor next_time = b.time + dt;
    const torch::Tensor go_on = (1 - b.terminal) * (next_time < 1 - 0.5 * dt).to(torch::kFloat32);
    torch::Tensor yc = b.cost + go_on * (next.probs * qc_target_->forward(CostInput(b.next_obs, next_time))).sum(-1);
    if (config_.clip_targets) yc = yc.clamp(0.0, config_.cost_max * static_cast<double>(config_.episode_steps));
    return yc;
  }
  torch::Tensor yc = b.cost + config_.gamma * (1 - b.terminal) * (next.probs * qc_target_->forward(b.next_obs)).sum(-1);
  if (config_.clip_targets) yc = yc.clamp(0.0, config_.cost_max / (1 - config_.gamma));
  return yc;
}

torch::Tensor SacLag::RewardTarget(const Batch& b) { return RewardTarget(b, EvaluatePolicy(actor_, b.next_obs)); }
torch::Tensor SacLag::CostTarget(const Batch& b) { return CostTarget(b, EvaluatePolicy(actor_, b.next_obs)); }

UpdateTargets SacLag::Targets(const Batch& b, const PolicyOutput& pi, double beta, UpdateMetrics& m) {
  UpdateTargets t;
  torch::NoGradGuard no_grad;
  const PolicyOutput next = EvaluatePolicy(actor_, b.next_obs);
  t.y = RewardTarget(b, next);
  if (config_.value_shaping) m.shaping = (beta * b.teacher_logp.clamp_min(config_.logp_floor)).mean().item<double>();
  if (config_.use_cost) t.yc = CostTarget(b, next);
  if (config_.compat_weighting || config_.value_shaping || config_.alpha_cql > 0) {
    const double n_teacher = b.source.sum().item<double>();
    m.teacher_share = n_teacher / static_cast<double>(b.source.size(0));
    if (config_.compat_weighting && n_teacher > 0) {
      // The current student before this step's actor update (spec §6.7 step 2).
      const torch::Tensor logp_s = PickAction(pi.log_probs.detach(), b.action);
      t.rho = CompatibilityWeights(logp_s, b.teacher_logp, b.source, config_.rho_min, config_.rho_max);
      m.rho_teacher = ((t.rho * b.source).sum() / n_teacher).item<double>();
    }
  }
  return t;
}

torch::Tensor SacLag::ActorLoss(const PolicyOutput& pi, const torch::Tensor& qmin, const torch::Tensor& qcs,
                                const torch::Tensor& rho, double alpha, double beta) const {
  torch::Tensor per_action = alpha * pi.log_probs - qmin;
  if (config_.use_cost) per_action = per_action + beta * qcs;
  torch::Tensor per_state = (pi.probs * per_action).sum(-1);
  if (rho.defined()) per_state = rho * per_state;
  torch::Tensor loss_pi = per_state.mean();
  if (config_.normalize_actor) loss_pi = loss_pi / (1 + beta);
  return loss_pi;
}

void SacLag::MultiplierStep(const Batch& b, const PolicyOutput& pi, const torch::Tensor& qcs, double beta,
                            UpdateMetrics& m) {
  const torch::Tensor per_row = (pi.probs.detach() * qcs).sum(-1);
  m.cost_estimate = per_row.mean().item<double>();
  bool estimated = true;
  if (config_.episodic_cost) {
    // The expected episode cost: Q_c at the episodes' first states (teacher rows never have t = 0). A batch
    // without such rows holds the multiplier and reports the last estimate.
    const torch::Tensor first = (b.time < 0.5 / static_cast<double>(config_.episode_steps)).to(torch::kFloat32);
    const double n_first = first.sum().item<double>();
    estimated = n_first > 0;
    if (estimated) last_cost_estimate_ = ((per_row * first).sum() / n_first).item<double>();
    m.cost_estimate = last_cost_estimate_;
  } else if (config_.student_rows_estimate) {
    // Over D^S rows only (a batch of teacher rows only keeps the all-rows mean).
    const torch::Tensor student = 1 - b.source;
    const double n_student = student.sum().item<double>();
    if (n_student > 0) m.cost_estimate = ((per_row * student).sum() / n_student).item<double>();
  }
  if (estimated && multiplier_->config().cadence == LagrangeCadence::kGradientStep) {
    m.loss_zeta = beta * (multiplier_->config().limit - m.cost_estimate);
    multiplier_->Update(m.cost_estimate);
  }
}

UpdateMetrics SacLag::Update(const Batch& b) {
  if (config_.engine == Engine::kNative) return UpdateNative(b);
  UpdateMetrics m;
  const double alpha = alpha_, beta = this->beta();  // the values before this step's updates (spec §1.5, §6.6)
  const bool cql = config_.alpha_cql > 0;
  // The actor's training pass (used in step 3) runs first: the actor does not change before then, so its output
  // on s also gives the current student's log pi for rho (spec §6.7 step 2) without another forward.
  const bool by_hand = config_.hand_backward;
  TrainPass actor_pass(actor_, tape_actor_, b.obs, by_hand);
  const PolicyOutput pi = PolicyFromLogits(actor_pass.out);
  const UpdateTargets targets = Targets(b, pi, beta, m);
  const torch::Tensor &y = targets.y, &yc = targets.yc, &rho = targets.rho;  // rho undefined: all 1
  // Plain mean over the rows of the (rho-)weighted squared errors (spec §6.10 #3).
  auto weighted_mse = [&](const torch::Tensor& q, const torch::Tensor& target, bool weighted) {
    return weighted && rho.defined() ? (rho * (q - target).square()).mean() : torch::mse_loss(q, target);
  };
  // 1. Reward critics (rho-weighted squared TD errors; EGPO-D's conservative term on takeover rows).
  const auto reward_critics = [&] {
    TrainPass pass1(q1_, tape_q1_, b.obs, by_hand), pass2(q2_, tape_q2_, b.obs, by_hand);
    const torch::Tensor &q1_all = pass1.out, &q2_all = pass2.out;
    const torch::Tensor q1 = PickAction(q1_all, b.action);
    const torch::Tensor q2 = PickAction(q2_all, b.action);
    torch::Tensor loss_q = weighted_mse(q1, y, true) + weighted_mse(q2, y, true);
    if (cql) {
      const torch::Tensor& proposed = b.proposal;
      const torch::Tensor gap1 = q1 - PickAction(q1_all, proposed), gap2 = q2 - PickAction(q2_all, proposed);
      loss_q = 0.5 * loss_q - config_.alpha_cql * ((b.source * gap1).mean() + (b.source * gap2).mean());
    }
    Step(flat_q_, opt_q_, loss_q, {&pass1, &pass2}, config_.grad_clip);
    m.loss_q = loss_q.item<double>();
    m.q_mean = q1.mean().item<double>();
  };
  // 2. Cost critic.
  const auto cost_critic = [&] {
    TrainPass pass(qc_, tape_qc_, CostInput(b.obs, b.time), by_hand);
    const torch::Tensor loss_qc = weighted_mse(PickAction(pass.out, b.action), yc, config_.rho_on_cost_critic);
    Step(flat_qc_, opt_qc_, loss_qc, {&pass}, config_.grad_clip);
    m.loss_qc = loss_qc.item<double>();
  };
  if (!config_.use_cost) {
    reward_critics();
  } else if (config_.parallel_critics) {
    RunConcurrently(reward_critics, cost_critic);
  } else {
    reward_critics();
    cost_critic();
  }
  // 3. Actor, against the updated critics.
  torch::Tensor qmin, qcs;
  {
    torch::NoGradGuard no_grad;
    qmin = torch::min(q1_->forward(b.obs), q2_->forward(b.obs));
    if (config_.use_cost) qcs = qc_->forward(CostInput(b.obs, b.time));
  }
  const torch::Tensor loss_pi = ActorLoss(pi, qmin, qcs, rho, alpha, beta);
  Step(flat_actor_, opt_actor_, loss_pi, {&actor_pass}, config_.grad_clip);
  m.loss_pi = loss_pi.item<double>();
  // 4. Temperature: log alpha falls when the entropy is above the target.
  const torch::Tensor entropy = -(pi.probs * pi.log_probs).sum(-1).detach();
  const torch::Tensor loss_alpha = (log_alpha_ * (entropy - target_entropy_)).mean();
  Step(*opt_alpha_, loss_alpha);
  alpha_ = log_alpha_.exp().item<double>();
  m.loss_alpha = loss_alpha.item<double>();
  m.entropy = entropy.mean().item<double>();
  // 5. Multiplier (mode A): beta rises when the policy's cost-to-go estimate exceeds the budget.
  if (config_.use_cost) MultiplierStep(b, pi, qcs, beta, m);
  // 6. Targets.
  PolyakUpdate(flat_q_target_, flat_q_, config_.polyak);
  if (config_.use_cost) PolyakUpdate(flat_qc_target_, flat_qc_, config_.polyak);
  m.alpha = alpha_;
  m.beta = this->beta();
  return m;
}

void SacLag::InitFromTeacher(SacLag& teacher) {
  HardCopy(*actor_, *teacher.actor_);
  HardCopy(*q1_, *teacher.q1_);
  HardCopy(*q2_, *teacher.q2_);
  HardCopy(*q1_target_, *teacher.q1_);
  HardCopy(*q2_target_, *teacher.q2_);
  // A teacher without a cost critic (SAC, the paper's) leaves the student its own fresh one.
  if (teacher.config_.use_cost) {
    HardCopy(*qc_, *teacher.qc_);
    HardCopy(*qc_target_, *teacher.qc_);
  }
  {
    torch::NoGradGuard no_grad;
    log_alpha_.copy_(teacher.log_alpha_);
  }
  alpha_ = log_alpha_.exp().item<double>();
}

std::int64_t SacLag::Act(const float* obs, bool greedy) {
  torch::NoGradGuard no_grad;
  const torch::Tensor x = torch::from_blob(const_cast<float*>(obs), {1, config_.obs_dim}, torch::kFloat32);
  // fp32 whatever the training precision: batch-1 bf16 products are slower (54 vs 28 us here), and the behaviour
  // policy is then exactly the saved one.
  const torch::Tensor logits = actor_->forward(x, Precision::kFp32);
  if (greedy) return logits.argmax(-1).item<std::int64_t>();
  const torch::Tensor probs = torch::softmax(logits, -1);
  return torch::multinomial(probs, 1, false, generator_).item<std::int64_t>();
}

torch::Tensor SacLag::Probabilities(const torch::Tensor& obs) {
  torch::NoGradGuard no_grad;
  return EvaluatePolicy(actor_, obs).probs;
}

void SacLag::Save(torch::serialize::OutputArchive& archive) const {
  auto save_module = [&](const char* name, const Mlp& m) {
    torch::serialize::OutputArchive sub;
    m->save(sub);
    archive.write(name, sub);
  };
  save_module("actor", actor_);
  save_module("q1", q1_);
  save_module("q2", q2_);
  save_module("qc", qc_);
  save_module("q1_target", q1_target_);
  save_module("q2_target", q2_target_);
  save_module("qc_target", qc_target_);
  archive.write("log_alpha", log_alpha_);
  archive.write("multiplier", DoublesTensor(multiplier_->State()));
  auto save_opt = [&](const char* name, const torch::optim::Optimizer& o) {
    torch::serialize::OutputArchive sub;
    o.save(sub);
    archive.write(name, sub);
  };
  opt_actor_.Save(archive, "adam_actor");
  opt_q_.Save(archive, "adam_q");
  opt_qc_.Save(archive, "adam_qc");
  save_opt("opt_alpha", *opt_alpha_);
  archive.write("generator_state", generator_.get_state());
  archive.write("last_cost_estimate", DoublesTensor({last_cost_estimate_}));
}

void SacLag::Load(torch::serialize::InputArchive& archive) {
  auto load_module = [&](const char* name, Mlp& m) {
    torch::serialize::InputArchive sub;
    archive.read(name, sub);
    LoadInPlace(*m, sub);
    RequireFiniteParameters(*m, name);
  };
  load_module("actor", actor_);
  load_module("q1", q1_);
  load_module("q2", q2_);
  load_module("qc", qc_);
  load_module("q1_target", q1_target_);
  load_module("q2_target", q2_target_);
  load_module("qc_target", qc_target_);
  {
    torch::NoGradGuard no_grad;
    torch::Tensor t;
    archive.read("log_alpha", t);
    if (!torch::isfinite(t).all().item<bool>()) throw std::runtime_error("the temperature log_alpha is not finite");
    log_alpha_.copy_(t);
  }
  // Checkpoints before the one-multiplier module kept zeta / lambda as tensors with torch Adam states: their
  // value carries over, the dual optimiser restarts.
  torch::Tensor state;
  if (archive.try_read("multiplier", state)) {
    multiplier_->SetState(FiniteDoubles(state, "Lagrange multiplier's state"));
  } else if (config_.lagrange_mode != LagrangeMode::kExternal) {
    torch::Tensor legacy;
    archive.read(config_.lagrange_mode == LagrangeMode::kQBudget ? "zeta" : "lambda", legacy);
    std::vector<double> s = multiplier_->State();
    s[0] = legacy.item<double>();
    multiplier_->SetState(s);
  }
  auto load_opt = [&](const char* name, torch::optim::Optimizer& o) {
    torch::serialize::InputArchive sub;
    archive.read(name, sub);
    o.load(sub);
  };
  std::vector<torch::Tensor> q_params = q1_->parameters();
  for (auto& p : q2_->parameters()) q_params.push_back(p);
  opt_actor_.Load(archive, "adam_actor", "opt_actor", actor_->parameters());
  opt_q_.Load(archive, "adam_q", "opt_q", q_params);
  opt_qc_.Load(archive, "adam_qc", "opt_qc", qc_->parameters());
  load_opt("opt_alpha", *opt_alpha_);
  torch::Tensor g;
  archive.read("generator_state", g);
  generator_.set_state(g);
  alpha_ = log_alpha_.exp().item<double>();
  torch::Tensor last;  // absent before the episodic cost option
  last_cost_estimate_ = archive.try_read("last_cost_estimate", last) ? TensorDoubles(last).at(0) : 0.0;
}

}  // namespace sratrl::rl
