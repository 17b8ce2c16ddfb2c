#include "sratrl/rl/ppo_lag.h"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "run_files.h"
#include "sratrl/core/atomic_file.h"
#include "sratrl/core/check.h"
#include "sratrl/rl/networks.h"

namespace sratrl::rl {

const char* PpoLagrangianName(PpoLagrangian l) { return l == PpoLagrangian::kPid ? "pid" : "naive"; }

PpoLagrangian ParsePpoLagrangian(const std::string& name) {
  for (const PpoLagrangian l : {PpoLagrangian::kNaive, PpoLagrangian::kPid}) {
    if (name == PpoLagrangianName(l)) return l;
  }
  throw InputError("unknown Lagrangian '" + name + "' (naive or pid)");
}

LagrangeConfig PpoLagConfig::Multiplier() const {
  LagrangeConfig m;
  m.cadence = LagrangeCadence::kEpoch;
  m.limit = cost_limit;
  m.init = lambda_init;
  m.episode_window = episode_window;
  if (lagrangian == PpoLagrangian::kPid) {
    m.rule = LagrangeRule::kPid;
    m.kp = kp;
    m.ki = ki;
    m.kd = kd;
    m.d_delay = d_delay;
    m.ema_p = pid_ema_p;
    m.ema_d = pid_ema_d;
    m.max_value = penalty_max;
  } else {
    m.rule = LagrangeRule::kProjectedAdam;
    m.lr = lambda_lr;
    m.adam_eps = 1e-8;  // torch's Adam default, as OmniSafe
    m.max_step = lambda_lr;
  }
  return m;
}

std::vector<double> Gae(const std::vector<double>& x, const std::vector<double>& v, double bootstrap, double gamma,
                        double lambda) {
  std::vector<double> adv(x.size());
  double next_value = bootstrap, acc = 0;
  for (std::size_t k = x.size(); k-- > 0;) {
    const double delta = x[k] + gamma * next_value - v[k];
    acc = delta + gamma * lambda * acc;
    adv[k] = acc;
    next_value = v[k];
  }
  return adv;
}

namespace {

torch::Tensor Column(const std::vector<double>& v) {
  return torch::tensor(v, torch::TensorOptions().dtype(torch::kFloat64)).to(torch::kFloat32);
}

double Clip(Mlp& m, double limit) { return torch::nn::utils::clip_grad_norm_(m->parameters(), limit); }

torch::Tensor L2(Mlp& m) {
  torch::Tensor s = torch::zeros({});
  for (const auto& p : m->parameters()) s = s + p.square().sum();
  return s;
}

/// One epoch's on-policy data, with GAE per finished path (spec §3.3).
struct Rollout {
  std::vector<float> obs;
  std::vector<std::int64_t> actions;
  std::vector<double> logp_old, rewards, costs, values_r, values_c, adv_r, adv_c, ret_r, ret_c;
  std::size_t path_start = 0;
  double env_s = 0;

  /// Closes the path since the last one with bootstrap values for reward and cost.
  void FinishPath(double boot_r, double boot_c, const PpoLagConfig& p) {
    auto slice = [&](const std::vector<double>& v) {
      return std::vector<double>(v.begin() + static_cast<std::ptrdiff_t>(path_start), v.end());
    };
    const std::vector<double> vr = slice(values_r), vc = slice(values_c);
    const std::vector<double> ar = Gae(slice(rewards), vr, boot_r, p.gamma, p.lambda_gae_reward);
    const std::vector<double> ac = Gae(slice(costs), vc, boot_c, p.gamma, p.lambda_gae_cost);
    for (std::size_t k = 0; k < ar.size(); ++k) {
      adv_r.push_back(ar[k]);
      adv_c.push_back(ac[k]);
      ret_r.push_back(ar[k] + vr[k]);
      ret_c.push_back(ac[k] + vc[k]);
    }
    path_start = rewards.size();
  }
};

/// Sums over an epoch's minibatch steps.
struct PassSums {
  double loss_v = 0, loss_vc = 0, loss_pi = 0, entropy = 0;
  std::int64_t steps = 0;
};

}  // namespace

struct PpoTrainer::State {
  State(const env::EnvConfig& ec, const TrainConfig& tc, const PpoLagConfig& p, std::string dir)
      : env_config(ec),
        cfg(tc),
        ppo(p),
        out(std::move(dir)),
        env(ec),
        eval_env(ec),
        actor((torch::manual_seed(DeriveSeed(tc.seed, 0x1ea7)), Mlp(env.obs_size(), env::kNumActions, p.hidden, true))),
        vr(env.obs_size(), 1, p.hidden, true),
        vc(env.obs_size(), 1, p.hidden, true),
        multiplier(MakeLagrangeMultiplier(p.Multiplier())),
        episode_window(p.episode_window),
        generator(torch::make_generator<torch::CPUGeneratorImpl>(DeriveSeed(tc.seed, 0x9e0))) {
    opt_actor = std::make_unique<torch::optim::Adam>(actor->parameters(), torch::optim::AdamOptions(p.lr));
    opt_vr = std::make_unique<torch::optim::Adam>(vr->parameters(), torch::optim::AdamOptions(p.lr));
    opt_vc = std::make_unique<torch::optim::Adam>(vc->parameters(), torch::optim::AdamOptions(p.lr));
  }

  [[nodiscard]] double Multiplier() const { return multiplier->value(); }

  // train.json: the full training configuration.
  [[nodiscard]] nlohmann::json TrainJson() const {
    nlohmann::json j = CommonTrainJson(std::string(Info(Method::kPpoLag).name), cfg, ppo.hidden);
    j.update({{"activation", "tanh"},
              {"lr", ppo.lr},
              {"gamma", ppo.gamma},
              {"lambda_gae_reward", ppo.lambda_gae_reward},
              {"lambda_gae_cost", ppo.lambda_gae_cost},
              {"clip_ratio", ppo.clip_ratio},
              {"target_kl", ppo.target_kl},
              {"entropy_coef", ppo.entropy_coef},
              {"grad_clip", ppo.grad_clip},
              {"critic_l2", ppo.critic_l2},
              {"update_iters", ppo.update_iters},
              {"minibatch", ppo.minibatch},
              {"linear_lr_decay", ppo.linear_lr_decay},
              {"lagrangian", PpoLagrangianName(ppo.lagrangian)},
              {"cost_limit", ppo.cost_limit},
              {"lambda_init", ppo.lambda_init},
              {"lambda_lr", ppo.lambda_lr},
              {"episode_window", ppo.episode_window},
              {"pid", {ppo.kp, ppo.ki, ppo.kd, ppo.d_delay}}});
    return j;
  }

  // The checkpoint's learner archive: the three networks (the actor under "actor", the layout FrozenPolicy reads) and
  // their optimisers, each a sub-archive under its name; Save and Load visit them in this one list.
  template <class Self, class Visit>
  static void ForEachPart(Self& self, Visit visit) {
    visit("actor", *self.actor);
    visit("vr", *self.vr);
    visit("vc", *self.vc);
    visit("opt_actor", *self.opt_actor);
    visit("opt_vr", *self.opt_vr);
    visit("opt_vc", *self.opt_vc);
  }

  void Save(torch::serialize::OutputArchive& a) const {
    torch::serialize::OutputArchive learner;
    ForEachPart(*this, [&](const char* name, const auto& saveable) {
      torch::serialize::OutputArchive s;
      saveable.save(s);
      learner.write(name, s);
    });
    a.write("learner", learner);
    a.write("multiplier", DoublesTensor(multiplier->State()));
    a.write("episode_window", DoublesTensor(episode_window.State()));
    std::vector<double> counters = tally.State();
    counters.insert(counters.begin(), static_cast<double>(t));
    a.write("counters", DoublesTensor(counters));
    a.write("generator_state", generator.get_state());
  }

  std::int64_t Load(torch::serialize::InputArchive& a) {  // returns the step count
    torch::serialize::InputArchive learner;
    a.read("learner", learner);
    ForEachPart(*this, [&](const char* name, auto& loadable) {
      torch::serialize::InputArchive s;
      learner.read(name, s);
      loadable.load(s);
    });
    RequireFiniteParameters(*actor, "actor");
    RequireFiniteParameters(*vr, "reward value");
    RequireFiniteParameters(*vc, "cost value");
    multiplier->SetState(FiniteDoubles(ReadTensor(a, "multiplier"), "Lagrange multiplier's state"));
    episode_window.SetState(TensorDoubles(ReadTensor(a, "episode_window")));
    std::vector<double> c = TensorDoubles(ReadTensor(a, "counters"));
    if (c.empty()) throw InputError("corrupt checkpoint: counters");
    t = CountFromState(c[0], "the step count");
    tally.SetState({c.begin() + 1, c.end()});
    generator.set_state(ReadTensor(a, "generator_state"));
    return t;
  }

  /// One epoch's rollout of n steps; the env is reset at every epoch start (OmniSafe), from a seed of its own so
  /// that no env state needs to be checkpointed. Episodes never cross PPO's epochs.
  Rollout Collect(std::int64_t epoch, std::int64_t n) {
    const auto d = static_cast<std::size_t>(env.obs_size());
    Rollout data;
    std::vector<float> obs(d), next_obs(d);
    data.obs.reserve(static_cast<std::size_t>(n) * d);
    env.Reset(DeriveSeed(cfg.seed, 0xe90c0000ULL + static_cast<std::uint64_t>(epoch)), obs.data());
    TrainingRecorder recorder(out, cfg.record_every_epochs);
    recorder.EpisodeStart(env, epoch);
    tally.StartEpoch();
    tally.current = {};  // the episode cut at the last epoch's end is dropped with the env reset
    const auto t0 = std::chrono::steady_clock::now();
    torch::NoGradGuard no_grad;
    for (std::int64_t k = 0; k < n; ++k) {
      const torch::Tensor x = torch::from_blob(obs.data(), {1, static_cast<std::int64_t>(d)});
      const torch::Tensor log_probs = torch::log_softmax(actor->forward(x), -1);
      const std::int64_t a = torch::multinomial(log_probs.exp(), 1, false, generator).item<std::int64_t>();
      const auto [v_r, v_c] = Values(obs);
      const env::StepResult r = env.Step(static_cast<int>(a), next_obs.data());
      recorder.Step(env, static_cast<int>(a), r, false);
      data.obs.insert(data.obs.end(), obs.begin(), obs.end());
      data.actions.push_back(a);
      data.logp_old.push_back(log_probs[0][a].item<double>());
      data.rewards.push_back(r.reward);
      data.costs.push_back(r.cost);
      data.values_r.push_back(v_r);
      data.values_c.push_back(v_c);
      ++t;
      tally.Step(r);
      const bool done = r.terminated || r.truncated;
      if (done) episode_window.Push(tally.EpisodeEnd(r.info.crashed, t, {}, files.episodes_csv).cost);
      // Bootstrap: 0 after a terminal step, V(final obs) after a truncation or at the epoch cut (spec §3.3).
      if (r.terminated) {
        data.FinishPath(0.0, 0.0, ppo);
      } else if (r.truncated || k + 1 == n) {
        const auto [b_r, b_c] = Values(next_obs);
        data.FinishPath(b_r, b_c, ppo);
      }
      if (done) {
        recorder.EpisodeEnd(epoch);
        env.Reset(std::nullopt, obs.data());
        recorder.EpisodeStart(env, epoch);
      } else {
        obs.swap(next_obs);
      }
    }
    data.env_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return data;
  }

  [[nodiscard]] std::pair<double, double> Values(const std::vector<float>& o) {
    const torch::Tensor x = torch::from_blob(const_cast<float*>(o.data()), {1, static_cast<std::int64_t>(o.size())});
    return std::pair{vr->forward(x).item<double>(), vc->forward(x).item<double>()};
  }

  /// Passes of minibatch steps (V_r, V_c, actor) over the rollout, stopped early once KL(old || new) > target_kl;
  /// advantages: the reward's standardised, the cost's centred only, combined with the multiplier `lam`.
  PassSums Update(const Rollout& data, std::int64_t epoch, double lam) {
    const PpoLagConfig& p = ppo;
    const auto n = static_cast<std::int64_t>(data.actions.size());
    const auto d = static_cast<std::int64_t>(env.obs_size());
    const torch::Tensor o = torch::from_blob(const_cast<float*>(data.obs.data()), {n, d}).clone();
    const torch::Tensor act = torch::tensor(data.actions, torch::kInt64);
    const torch::Tensor lp_old = Column(data.logp_old);
    torch::Tensor ar = Column(data.adv_r), ac = Column(data.adv_c);
    ar = (ar - ar.mean()) / (ar.std(false) + 1e-8);
    ac = ac - ac.mean();
    const torch::Tensor adv = (ar - lam * ac) / (1 + lam);
    const torch::Tensor rr = Column(data.ret_r), rc = Column(data.ret_c);
    torch::Tensor old_log_probs;
    {
      torch::NoGradGuard no_grad;
      old_log_probs = torch::log_softmax(actor->forward(o), -1);
    }
    // The actor's learning rate falls linearly over the epochs (set from the epoch, so a resumed run agrees).
    if (p.linear_lr_decay) {
      const std::int64_t total_epochs = (cfg.total_steps + cfg.epoch_steps - 1) / cfg.epoch_steps;
      const double frac = 1.0 - static_cast<double>(epoch) / static_cast<double>(total_epochs);
      for (auto& group : opt_actor->param_groups()) {
        static_cast<torch::optim::AdamOptions&>(group.options()).lr(p.lr * frac);
      }
    }
    PassSums sums;
    for (std::int64_t pass = 0; pass < p.update_iters; ++pass) {
      const torch::Tensor perm = torch::randperm(n, generator, torch::TensorOptions().dtype(torch::kInt64));
      for (std::int64_t start = 0; start < n; start += p.minibatch) {
        const torch::Tensor idx = perm.slice(0, start, std::min(start + p.minibatch, n));
        MinibatchStep(o.index_select(0, idx), rr.index_select(0, idx), rc.index_select(0, idx),
                      act.index_select(0, idx), lp_old.index_select(0, idx), adv.index_select(0, idx), sums);
      }
      torch::NoGradGuard no_grad;
      const torch::Tensor new_log_probs = torch::log_softmax(actor->forward(o), -1);
      // Mean over the batch (the categorical port of OmniSafe's sum(-1), spec §3.9).
      const double kl = (old_log_probs.exp() * (old_log_probs - new_log_probs)).sum(-1).mean().item<double>();
      if (kl > p.target_kl) break;
    }
    return sums;
  }

  void MinibatchStep(const torch::Tensor& ob, const torch::Tensor& ret_r, const torch::Tensor& ret_c,
                     const torch::Tensor& act, const torch::Tensor& lp_old, const torch::Tensor& a_mb, PassSums& sums) {
    const PpoLagConfig& p = ppo;
    const torch::Tensor loss_vr = (vr->forward(ob).squeeze(1) - ret_r).square().mean() + p.critic_l2 * L2(vr);
    opt_vr->zero_grad();
    loss_vr.backward();
    Clip(vr, p.grad_clip);
    opt_vr->step();
    const torch::Tensor loss_vc = (vc->forward(ob).squeeze(1) - ret_c).square().mean() + p.critic_l2 * L2(vc);
    opt_vc->zero_grad();
    loss_vc.backward();
    Clip(vc, p.grad_clip);
    opt_vc->step();
    const torch::Tensor log_probs = torch::log_softmax(actor->forward(ob), -1);
    const torch::Tensor logp = log_probs.gather(1, act.view({-1, 1})).squeeze(1);
    const torch::Tensor ratio = (logp - lp_old).exp();
    const torch::Tensor surrogate = torch::min(ratio * a_mb, ratio.clamp(1 - p.clip_ratio, 1 + p.clip_ratio) * a_mb);
    const torch::Tensor entropy = -(log_probs.exp() * log_probs).sum(-1).mean();
    const torch::Tensor loss_pi = -surrogate.mean() - p.entropy_coef * entropy;
    opt_actor->zero_grad();
    loss_pi.backward();
    Clip(actor, p.grad_clip);
    opt_actor->step();
    sums.loss_v += loss_vr.item<double>();
    sums.loss_vc += loss_vc.item<double>();
    sums.loss_pi += loss_pi.item<double>();
    sums.entropy += entropy.item<double>();
    ++sums.steps;
  }

  /// The epoch's row after its greedy evaluation; the update is the epoch's last step, so it is checked here,
  /// before its commit and the next epoch's rollout.
  EpochRow Row(std::int64_t epoch, double lam, const PassSums& sums) {
    const auto d = env.obs_size();
    const Evaluation ev = Evaluate(
        eval_env,
        [&](const float* x) {
          torch::NoGradGuard no_grad;
          const torch::Tensor in = torch::from_blob(const_cast<float*>(x), {1, d});
          return static_cast<int>(actor->forward(in).argmax(-1).item<std::int64_t>());
        },
        cfg.eval_episodes);
    EpochRow row;
    tally.FillRow(row, static_cast<std::size_t>(epoch + 1), t, ev);
    row.multiplier = lam;
    const auto ns = static_cast<double>(std::max<std::int64_t>(sums.steps, 1));
    row.entropy = sums.entropy / ns;
    row.loss_q = sums.loss_v / ns;
    row.loss_qc = sums.loss_vc / ns;
    row.loss_pi = sums.loss_pi / ns;
    row.train_crashes_student = row.train_crashes_total;
    row.train_cost_student = row.train_cost_total;
    row.q_mean = std::nan("");  // no Q critic
    RequireFinite(epoch + 1,
                  {{"loss_v", row.loss_q}, {"loss_vc", row.loss_qc}, {"loss_pi", row.loss_pi},
                   {"multiplier", row.multiplier}},
                  {{"actor", actor.ptr().get()}, {"vr", vr.ptr().get()}, {"vc", vc.ptr().get()}}, out);
    return row;
  }
  env::EnvConfig env_config;
  TrainConfig cfg;
  PpoLagConfig ppo;
  std::string out;
  env::HighwayEnv env, eval_env;
  Mlp actor, vr, vc;
  std::unique_ptr<torch::optim::Adam> opt_actor, opt_vr, opt_vc;
  std::unique_ptr<LagrangeMultiplier> multiplier;
  RecentMean episode_window;  // costs of the last finished episodes
  torch::Generator generator;
  std::int64_t t = 0;
  EpisodeTally tally;
  RunRows files;  // metrics, episodes and timing rows
};

PpoTrainer::PpoTrainer(const env::EnvConfig& env_config, const TrainConfig& train, const PpoLagConfig& ppo,
                       std::string out_dir) {
  if (train.epoch_steps <= 0 || train.total_steps <= 0 || ppo.minibatch <= 0 || ppo.update_iters < 0) {
    throw InputError("steps, epoch, minibatch and update passes must be positive");
  }
  s_ = std::make_unique<State>(env_config, train, ppo, std::move(out_dir));
}

PpoTrainer::~PpoTrainer() = default;
const std::vector<EpochRow>& PpoTrainer::rows() const { return s_->files.epochs; }
double PpoTrainer::lambda() const { return s_->Multiplier(); }

void PpoTrainer::Run(bool resume, const EpochCallback& on_epoch) {
  State& s = *s_;
  torch::set_num_threads(s.cfg.torch_threads);
  const RunStart run_start = WriteOrCheckRunFiles(s.out, s.env_config, s.TrainJson(), resume);
  if (run_start.resume) {
    s.files.Resume(s.out, [&](torch::serialize::InputArchive& a) { return s.Load(a); }, *s.actor, s.cfg.total_steps);
  }
  using Clock = std::chrono::steady_clock;
  while (s.t < s.cfg.total_steps) {
    const auto epoch_start = Clock::now();
    const auto epoch = static_cast<std::int64_t>(s.files.epochs.size());
    const Rollout data = s.Collect(epoch, std::min(s.cfg.epoch_steps, s.cfg.total_steps - s.t));
    // The multiplier first, from the episodes that have just finished (skipped while none has).
    s.multiplier->Update(s.episode_window.Mean());
    const double lam = s.Multiplier();
    const auto g0 = Clock::now();
    const PassSums sums = s.Update(data, epoch, lam);
    const double grad_time = std::chrono::duration<double>(Clock::now() - g0).count();
    const EpochRow row = s.Row(epoch, lam, sums);
    const double wall = std::chrono::duration<double>(Clock::now() - epoch_start).count();
    s.files.CommitEpoch(row,
                        {wall, static_cast<double>(data.actions.size()), data.env_s, static_cast<double>(sums.steps),
                         grad_time},
                        s.out, [&](torch::serialize::OutputArchive& a) { s.Save(a); }, *s.actor);
    if (on_epoch) on_epoch(row, wall);
  }
}

}  // namespace sratrl::rl
