#include "sratrl/rl/trainer.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <bit>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <tuple>
#include <nlohmann/json.hpp>

#include "sratrl/core/atomic_file.h"
#include "sratrl/core/check.h"
#include "sratrl/env/highway_env.h"
#include "sratrl/rl/policy_io.h"
#include "run_common.h"

namespace sratrl::rl {
std::string EpochCsvHeader() {
  std::string h;
#define SRATRL_EPOCH_NAME(name) h += (h.empty() ? "" : ",") + std::string(#name);
  SRATRL_EPOCH_COLUMNS(SRATRL_EPOCH_NAME)
#undef SRATRL_EPOCH_NAME
  return h + "\n";
}

std::string EpochCsvLine(const EpochRow& r) {
  std::string line;
#define SRATRL_EPOCH_VALUE(name) line += (line.empty() ? "" : ",") + fmt::format("{}", r.name);
  SRATRL_EPOCH_COLUMNS(SRATRL_EPOCH_VALUE)
#undef SRATRL_EPOCH_VALUE
  return line + "\n";
}

std::vector<EpochRow> ParseEpochCsv(const std::string& csv) {
  std::vector<EpochRow> out;
  std::istringstream lines(csv);
  std::string line;
  while (std::getline(lines, line)) {
    if (line.empty()) continue;
    std::istringstream cells(line);
    std::string cell;
    EpochRow r;
    bool ok = true;
    auto next = [&](double& field) {
      if (!ok || !std::getline(cells, cell, ',')) {
        ok = false;
        return;
      }
      char* end = nullptr;
      field = std::strtod(cell.c_str(), &end);
      ok = end != cell.c_str() && *end == '\0';
    };
#define SRATRL_EPOCH_PARSE(name) next(r.name);
    SRATRL_EPOCH_COLUMNS(SRATRL_EPOCH_PARSE)
#undef SRATRL_EPOCH_PARSE
    if (!ok || std::getline(cells, cell, ',')) throw InputError("malformed metrics row '" + line + "'");
    out.push_back(r);
  }
  return out;
}

bool UsesTeacher(const std::string& algo) { return algo == "sratrl" || algo == "egpo" || algo == "ft"; }

struct Trainer::State {
  State(const env::EnvConfig& ec, const TrainConfig& c, std::string dir)
      : env_config(ec),
        cfg(Resolve(c, ec)),
        out(std::move(dir)),
        env(ec),
        eval_env(ec),
        buffer(c.buffer_capacity, env.obs_size()),
        teacher_buffer(cfg.algo == "sratrl" ? c.buffer_capacity : 1, env.obs_size()),
        replay_rng(DeriveSeed(c.seed, 0x5e9a)),
        teacher_rng(DeriveSeed(c.seed, 0x7eac)),
        window(cfg.sratrl.window_epochs),
        episode_window(cfg.sac.Multiplier().episode_window),
        tau(cfg.sratrl.ci ? cfg.sratrl.tau0 : cfg.sratrl.tau_fixed) {
    learner = std::make_unique<SacLag>(cfg.sac, DeriveSeed(c.seed, 0x1ea7));
    if (cfg.algo == "sratrl" || cfg.algo == "egpo") {
      teacher = std::make_unique<FrozenPolicy>(cfg.teacher);
      teacher->RequireObsDim(env.obs_size(), fmt::format("the teacher '{}'", cfg.teacher));
    } else if (cfg.algo == "ft") {
      const std::unique_ptr<SacLag> source = LoadLearner(cfg.teacher);
      if (source->config().obs_dim != cfg.sac.obs_dim || source->config().hidden != cfg.sac.hidden) {
        throw InputError(fmt::format("ft: the teacher '{}' has observation width {} and hidden sizes [{}]; this run {} "
                                     "and [{}]: fine-tuning copies its networks, so both must match",
                                     cfg.teacher, source->config().obs_dim, fmt::join(source->config().hidden, ", "),
                                     cfg.sac.obs_dim, fmt::join(cfg.sac.hidden, ", ")));
      }
      if (source->config().critic_layer_norm != cfg.sac.critic_layer_norm ||
          (source->config().use_cost && source->config().episodic_cost != cfg.sac.episodic_cost)) {
        throw InputError(fmt::format("ft: the teacher '{}' has other critics (critic_layer_norm {}, episodic cost {}; "
                                     "this run {}, {}): use the teacher's --critic-norm and --cost-horizon",
                                     cfg.teacher, source->config().critic_layer_norm, source->config().episodic_cost,
                                     cfg.sac.critic_layer_norm, cfg.sac.episodic_cost));
      }
      learner->InitFromTeacher(*source);
    }
    obs.resize(static_cast<std::size_t>(env.obs_size()));
    next_obs.resize(obs.size());
  }

  static TrainConfig Resolve(TrainConfig c, const env::EnvConfig& ec) {
    const env::HighwayEnv probe(ec);
    c.sac.obs_dim = probe.obs_size();
    c.sac.num_actions = env::kNumActions;
    c.sac.episode_steps = probe.max_episode_steps();
    std::tie(c.sac.reward_min, c.sac.reward_max) = probe.reward_range();
    c.sac.use_cost = c.algo != "sac";
    if (c.algo == "sratrl") {
      c.sac.value_shaping = c.sratrl.rs;
      c.sac.compat_weighting = c.sratrl.cw;
    }
    if (c.algo == "egpo") {  // spec §4.3-4.4: the multiplier is EGPO's PID on takeovers, the actor loss normalised
      c.sac.lagrange_mode = "external";
      LagrangeConfig& m = c.sac.multiplier;
      m.rule = LagrangeRule::kSoftplusPid;
      m.cadence = LagrangeCadence::kEpisodeEnd;
      m.limit = c.egpo.takeover_limit;
      m.init = c.egpo.lambda0;
      m.kp = c.egpo.kp;
      m.ki = c.egpo.ki;
      m.kd = c.egpo.kd;
      m.episode_window = c.egpo.window_episodes;
      c.sac.alpha_cql = c.egpo.alpha_cql;
      c.sac.reward_min -= c.egpo.native_cost_weight;  // it learns from r - w_c c
      c.sac.normalize_actor = true;
      c.sac.lambda_init = c.egpo.lambda0;
    }
    return c;
  }

  // train.json: the full training configuration.
  [[nodiscard]] nlohmann::json TrainJson() const {
    const SacLagConfig& q = cfg.sac;
    nlohmann::json j = CommonTrainJson(cfg.algo, cfg, q.hidden);
    j.update({{"teacher", cfg.teacher},
              {"teacher_digest", UsesTeacher(cfg.algo) ? TeacherDigest(cfg.teacher, cfg.algo == "ft") : ""},
              {"update_every", cfg.update_every},
              {"updates_per_phase", cfg.updates_per_phase},
              {"update_after", cfg.update_after},
              {"batch", cfg.batch},
              {"buffer_capacity", cfg.buffer_capacity},
              {"gamma", q.gamma},
              {"lr_actor", q.lr_actor},
              {"lr_critic", q.lr_critic},
              {"lr_cost_critic", q.lr_cost_critic},
              {"lr_alpha", q.lr_alpha},
              {"lr_beta", q.lr_beta},
              {"beta_min", q.beta_min},
              {"dual_adam_eps", q.dual_adam_eps},
              {"polyak", q.polyak},
              {"target_entropy_scale", q.target_entropy_scale},
              {"adam_eps", q.adam_eps},
              {"grad_clip", q.grad_clip},
              {"init_log_alpha", q.init_log_alpha},
              {"lagrange_mode", q.lagrange_mode},
              {"lagrange_rule", LagrangeRuleName(q.Multiplier().rule)},
              {"multiplier_limit", q.Multiplier().limit},
              {"cost_estimate_rows", q.student_rows_estimate ? "student" : "all"},
              {"cost_limit", q.cost_limit},
              {"q_budget", q.QBudget()},
              {"episode_steps", q.episode_steps},
              {"normalize_actor", q.normalize_actor},
              {"clip_targets", q.clip_targets},
              {"critic_layer_norm", q.critic_layer_norm},
              {"precision", PrecisionName(q.precision)},
              {"parallel_critics", q.parallel_critics},
              {"cost_horizon", q.episodic_cost ? "episode" : "bootstrap"}});
    if (cfg.algo == "sratrl") {
      const SratrlConfig& r = cfg.sratrl;
      j["sratrl"] = {{"ci", r.ci},           {"rs", r.rs},
                     {"cw", r.cw},           {"tau0", r.tau0},
                     {"tau_max", r.tau_max}, {"tau_fixed", r.tau_fixed},
                     {"kappa", r.kappa},     {"r_star", r.r_star},
                     {"window_epochs", r.window_epochs}, {"eta_min", r.eta_min},
                     {"eta_max", r.eta_max}, {"teacher_greedy", r.teacher_greedy},
                     {"rho_min", q.rho_min}, {"rho_max", q.rho_max},
                     {"logp_floor", q.logp_floor}, {"rho_on_cost_critic", q.rho_on_cost_critic}};
    }
    if (cfg.algo == "egpo") {
      const EgpoConfig& e = cfg.egpo;
      j["egpo"] = {{"epsilon", e.epsilon},
                   {"alpha_cql", e.alpha_cql},
                   {"takeover_limit", e.takeover_limit},
                   {"kp", e.kp},
                   {"ki", e.ki},
                   {"kd", e.kd},
                   {"window_episodes", e.window_episodes},
                   {"lambda0", e.lambda0},
                   {"native_cost_weight", e.native_cost_weight},
                   {"one_step_delay", e.one_step_delay}};
    }
    return j;
  }

  // Behaviour-policy state that must survive a resume, flattened.
  std::vector<double> GuidanceState() const {
    std::vector<double> g = {latch.teacher ? 1.0 : 0.0, latch.c_prev, tau, egpo_flagged ? 1.0 : 0.0,
                             episode_teacher_steps, episode_teacher_cost, episode_takeovers, episode_first_teacher,
                             crashes_teacher, cost_teacher, eta};
    return g;
  }
  void SetGuidanceState(const std::vector<double>& g) {
    if (g.size() != 11) throw InputError("corrupt checkpoint: guidance state");
    latch.teacher = g[0] != 0;
    latch.c_prev = g[1];
    tau = g[2];
    egpo_flagged = g[3] != 0;
    episode_teacher_steps = g[4];
    episode_teacher_cost = g[5];
    episode_takeovers = g[6];
    episode_first_teacher = g[7];
    crashes_teacher = g[8];
    cost_teacher = g[9];
    eta = g[10];
  }

  static void WriteBuffer(torch::serialize::OutputArchive& a, const std::string& name, const ReplayBuffer& b) {
    const auto state = b.State();
    for (std::size_t k = 0; k < state.size(); ++k) a.write(name + "_" + std::to_string(k), state[k]);
    a.write(name + "_meta", torch::tensor({b.size(), b.next()}, torch::kInt64));
  }
  static void ReadBuffer(torch::serialize::InputArchive& a, const std::string& name, ReplayBuffer& b) {
    std::vector<torch::Tensor> state(8);
    for (std::size_t k = 0; k < state.size(); ++k) a.read(name + "_" + std::to_string(k), state[k]);
    torch::Tensor time;  // absent in checkpoints written before the time column
    if (a.try_read(name + "_8", time)) state.push_back(time);
    torch::Tensor meta;
    a.read(name + "_meta", meta);
    b.LoadState(state, meta[0].item<std::int64_t>(), meta[1].item<std::int64_t>());
  }
  void Save(torch::serialize::OutputArchive& a) const {
    torch::serialize::OutputArchive learner_archive;
    learner->Save(learner_archive);
    a.write("learner", learner_archive);
    WriteBuffer(a, "buffer", buffer);
    WriteBuffer(a, "teacher_buffer", teacher_buffer);
    a.write("env_state", DoublesTensor(env.GetState()));
    a.write("obs",
            torch::from_blob(const_cast<float*>(obs.data()), {static_cast<std::int64_t>(obs.size())}, torch::kFloat32)
                .clone());
    std::vector<double> counters = tally.State();
    counters.insert(counters.begin(), static_cast<double>(t));
    a.write("counters", DoublesTensor(counters));
    a.write("replay_rng", RngTensor(replay_rng));
    a.write("teacher_rng", RngTensor(teacher_rng));
    a.write("episode_window", DoublesTensor(episode_window.State()));
    a.write("guidance", DoublesTensor(GuidanceState()));
    a.write("window", DoublesTensor(window.State()));
  }

  std::int64_t Load(torch::serialize::InputArchive& a) {  // returns the step count
    torch::serialize::InputArchive learner_archive;
    a.read("learner", learner_archive);
    learner->Load(learner_archive);
    ReadBuffer(a, "buffer", buffer);
    ReadBuffer(a, "teacher_buffer", teacher_buffer);
    env.SetState(TensorDoubles(ReadTensor(a, "env_state")));
    const torch::Tensor o = ReadTensor(a, "obs").contiguous().to(torch::kFloat32);
    if (o.numel() != static_cast<std::int64_t>(obs.size())) throw InputError("corrupt checkpoint: observation");
    std::copy(o.data_ptr<float>(), o.data_ptr<float>() + o.numel(), obs.begin());
    const std::vector<double> c = TensorDoubles(ReadTensor(a, "counters"));
    if (c.size() != 8) throw InputError("corrupt checkpoint: counters");
    t = CountFromState(c[0], "the step count");
    tally.SetState({c.begin() + 1, c.end()});
    SetRng(replay_rng, ReadTensor(a, "replay_rng"));
    SetRng(teacher_rng, ReadTensor(a, "teacher_rng"));
    episode_window.SetState(TensorDoubles(ReadTensor(a, "episode_window")));
    SetGuidanceState(TensorDoubles(ReadTensor(a, "guidance")));
    window.SetState(TensorDoubles(ReadTensor(a, "window")));
    return t;
  }

  NamedModules Modules() {
    NamedModules m;
    for (auto [name, net] : {std::pair{"actor", &learner->actor()}, {"q1", &learner->q1()}, {"q2", &learner->q2()},
                             {"qc", &learner->qc()}}) {
      if (!net->is_empty()) m.emplace_back(name, net->ptr().get());
    }
    return m;
  }

  /// Who acts at this step, and what goes into the replay row.
  struct Decision {
    int action = 0;
    bool by_teacher = false;
    bool takeover_start = false;
    double extra = 0;  // sratrl: log pi_T(a|s); egpo: the student's proposal a_S
  };

  Decision Decide() {
    Decision d;
    if (cfg.algo == "sratrl") {
      const ActionProbs logp = teacher->LogProbs(obs.data());
      d.by_teacher = latch.TeacherActs(tau);
      if (d.by_teacher) {
        ActionProbs p{};
        for (std::size_t a = 0; a < p.size(); ++a) p[a] = std::exp(logp[a]);
        d.action = cfg.sratrl.teacher_greedy ? Argmax(p) : SampleAction(p, teacher_rng);
      } else {
        d.action = static_cast<int>(learner->Act(obs.data(), false));
      }
      d.extra = logp[static_cast<std::size_t>(d.action)];
    } else if (cfg.algo == "egpo") {
      const int proposal = static_cast<int>(learner->Act(obs.data(), false));
      ActionProbs p = teacher->LogProbs(obs.data());
      for (double& v : p) v = std::exp(v);
      const EgpoDecision e = EgpoDecide(proposal, p, egpo_flagged, cfg.egpo, teacher_rng);
      d.action = e.action;
      d.by_teacher = e.takeover;
      d.takeover_start = e.takeover_start;
      d.extra = proposal;
    } else {
      d.action = static_cast<int>(learner->Act(obs.data(), false));
    }
    return d;
  }

  env::EnvConfig env_config;
  TrainConfig cfg;
  std::string out;
  env::HighwayEnv env, eval_env;
  ReplayBuffer buffer, teacher_buffer;  // sratrl: D^S and D^T; the others use `buffer` only
  Pcg64 replay_rng, teacher_rng;
  std::unique_ptr<SacLag> learner;
  std::unique_ptr<FrozenPolicy> teacher;
  InterventionWindow window;
  RecentMean episode_window;  // the multiplier's estimate when it is an episode mean (mode B, EGPO)
  TakeoverLatch latch;
  double tau;
  double eta = std::nan("");  // SRATRL's replay mix, set at each epoch end (NaN before the first)
  bool egpo_flagged = false;
  std::vector<float> obs, next_obs;
  std::int64_t t = 0;
  double crashes_teacher = 0, cost_teacher = 0;
  double episode_teacher_steps = 0, episode_teacher_cost = 0, episode_takeovers = 0, episode_first_teacher = -1;
  EpisodeTally tally;
  RunRows files;  // metrics, episodes and timing rows
  TrainingRecorder recorder{out, cfg.record_every_epochs};
  [[nodiscard]] std::int64_t epoch() const { return static_cast<std::int64_t>(files.epochs.size()); }
};

Trainer::Trainer(const env::EnvConfig& env_config, const TrainConfig& config, std::string out_dir) {
  const std::string& a = config.algo;
  if (a != "sac-lag" && a != "sac" && a != "sratrl" && a != "egpo" && a != "ft") {
    throw InputError("unknown algorithm '" + a + "'");
  }
  if (UsesTeacher(a) && config.teacher.empty()) throw InputError("--algo " + a + " needs --teacher RUN_DIR");
  if (UsesTeacher(a) && !std::filesystem::exists(config.teacher + "/train.json")) {
    throw InputError("--teacher '" + config.teacher + "' is not a run directory (no train.json)");
  }
  if (config.epoch_steps <= 0 || config.update_every <= 0 || config.batch <= 0 || config.total_steps <= 0) {
    throw InputError("steps, epoch, update cadence and batch must be positive");
  }
  s_ = std::make_unique<State>(env_config, config, std::move(out_dir));
}

Trainer::~Trainer() = default;

const std::vector<EpochRow>& Trainer::rows() const { return s_->files.epochs; }
SacLag& Trainer::learner() { return *s_->learner; }

void Trainer::Run(bool resume, const std::function<void(const EpochRow&, double)>& on_epoch) {
  State& s = *s_;
  torch::set_num_threads(s.cfg.torch_threads);
  const RunStart run_start = WriteOrCheckRunFiles(s.out, s.env_config, s.TrainJson(), resume);
  resume = run_start.resume;
  if (resume) {
    s.files.Resume(s.out, [&](torch::serialize::InputArchive& a) { return s.Load(a); }, *s.learner->actor(), s.cfg.total_steps);
  } else {
    s.env.Reset(s.cfg.seed, s.obs.data());
    s.recorder.EpisodeStart(s.env, s.epoch());
  }
  const TrainConfig& c = s.cfg;
  const bool sratrl = c.algo == "sratrl", egpo = c.algo == "egpo";
  const LagrangeCadence multiplier_cadence = s.learner->multiplier().config().cadence;
  using Clock = std::chrono::steady_clock;
  auto epoch_start = Clock::now();
  double env_time = 0, grad_time = 0;
  std::int64_t grad_steps = 0;
  // Per-epoch accumulators (an epoch always starts right after a checkpoint, so none are saved).
  double teacher_steps = 0, takeovers = 0, sum_eta = 0, n_phases = 0;
  std::int64_t epoch_steps_done = 0;
  UpdateMetrics sum_m;
  std::int64_t n_m = 0;
  while (s.t < c.total_steps) {
    const auto t0 = Clock::now();
    const State::Decision d = s.Decide();
    const env::StepResult r = s.env.Step(d.action, s.next_obs.data());
    s.recorder.Step(s.env, d.action, r, d.by_teacher);
    // EGPO-D learns from r' = r - w_c c and constrains the takeover starts (spec §4.3).
    const double reward = egpo ? r.reward - c.egpo.native_cost_weight * r.cost : r.reward;
    const double cost = egpo ? (d.takeover_start ? 1.0 : 0.0) : r.cost;
    ReplayBuffer& target = sratrl && d.by_teacher ? s.teacher_buffer : s.buffer;
    target.Add(s.obs.data(), d.action, reward, cost, s.next_obs.data(), r.terminated, d.extra, d.by_teacher,
               static_cast<double>(s.tally.current.steps) / static_cast<double>(c.sac.episode_steps));
    s.window.Push(d.by_teacher);
    s.latch.Observe(r.cost);
    if (d.by_teacher) {
      if (s.episode_first_teacher < 0) s.episode_first_teacher = static_cast<double>(s.tally.current.steps);
      ++s.episode_teacher_steps;
      s.episode_teacher_cost += r.cost;
      s.cost_teacher += r.cost;
      ++teacher_steps;
    }
    if (d.takeover_start) ++s.episode_takeovers;
    s.tally.Step(r);  // training metrics are the task's own reward and cost, for every method
    s.obs.swap(s.next_obs);
    ++s.t;
    ++epoch_steps_done;
    if (r.terminated || r.truncated) {
      const EpisodeStats e =
          s.tally.EpisodeEnd(r.info.crashed, s.t,
                             {s.episode_teacher_steps, s.episode_first_teacher, s.episode_teacher_cost,
                              s.episode_takeovers},
                             s.files.episodes_csv);
      s.crashes_teacher += r.info.crashed && d.by_teacher ? 1 : 0;
      takeovers += s.episode_takeovers;
      // The constrained quantity per episode: EGPO-D's takeover starts, else the task's cost.
      s.episode_window.Push(egpo ? s.episode_takeovers : e.cost);
      if (multiplier_cadence == LagrangeCadence::kEpisodeEnd) s.learner->multiplier().Update(s.episode_window.Mean());
      s.latch.EpisodeEnd();
      s.egpo_flagged = false;
      s.episode_teacher_steps = s.episode_teacher_cost = s.episode_takeovers = 0;
      s.episode_first_teacher = -1;
      s.recorder.EpisodeEnd(s.epoch());
      s.env.Reset(std::nullopt, s.obs.data());
      s.recorder.EpisodeStart(s.env, s.epoch());
    }
    env_time += std::chrono::duration<double>(Clock::now() - t0).count();
    if (s.t % c.update_every == 0 && s.t >= c.update_after) {
      const auto g0 = Clock::now();
      // SRATRL's mix eta = clip(r-hat) is adapted at epoch ends (paper, section V); before the first one ends, the
      // running rate of the first epoch.
      const double eta = std::isnan(s.eta) ? std::clamp(s.window.Rate(), c.sratrl.eta_min, c.sratrl.eta_max) : s.eta;
      sum_eta += eta;
      ++n_phases;
      for (std::int64_t k = 0; k < c.updates_per_phase; ++k) {
        const Batch batch = sratrl ? ReplayBuffer::SampleMixed(s.buffer, s.teacher_buffer, eta, c.batch, s.replay_rng)
                                   : s.buffer.Sample(c.batch, s.replay_rng);
        const UpdateMetrics m = s.learner->Update(batch);
        sum_m.loss_q += m.loss_q;
        sum_m.loss_qc += m.loss_qc;
        sum_m.loss_pi += m.loss_pi;
        sum_m.loss_alpha += m.loss_alpha;
        sum_m.entropy += m.entropy;
        sum_m.cost_estimate += m.cost_estimate;
        sum_m.teacher_share += m.teacher_share;
        sum_m.rho_teacher += m.rho_teacher;
        sum_m.shaping += m.shaping;
        ++n_m;
      }
      if (multiplier_cadence == LagrangeCadence::kUpdatePhase) s.learner->multiplier().Update(s.episode_window.Mean());
      // Before the next action is drawn from a policy the phase may have broken (the running sums turn NaN too).
      RequireFinite(s.epoch() + 1,
                    {{"loss_q", sum_m.loss_q}, {"loss_qc", sum_m.loss_qc}, {"loss_pi", sum_m.loss_pi},
                     {"loss_alpha", sum_m.loss_alpha}, {"multiplier", s.learner->beta()},
                     {"temperature", s.learner->alpha()}},
                    s.Modules(), s.out);
      grad_steps += c.updates_per_phase;
      grad_time += std::chrono::duration<double>(Clock::now() - g0).count();
    }
    if (s.t % c.epoch_steps == 0 || s.t == c.total_steps) {
      s.window.EndEpoch();
      if (sratrl && c.sratrl.ci) s.tau = UpdateThreshold(s.tau, s.window.Rate(), c.sratrl);
      if (sratrl) s.eta = std::clamp(s.window.Rate(), c.sratrl.eta_min, c.sratrl.eta_max);
      const Evaluation ev = Evaluate(s.eval_env, [&](const float* o) { return static_cast<int>(s.learner->Act(o, true)); },
                                     c.eval_episodes);
      EpochRow row;
      s.tally.FillRow(row, s.files.epochs.size() + 1, s.t, ev);
      const auto ne = static_cast<double>(std::max<std::int64_t>(s.tally.finished, 1));
      row.multiplier = s.learner->beta();
      row.temperature = s.learner->alpha();
      const auto nm = static_cast<double>(std::max<std::int64_t>(n_m, 1));
      row.entropy = sum_m.entropy / nm;
      row.cost_estimate = sum_m.cost_estimate / nm;
      row.loss_q = sum_m.loss_q / nm;
      row.loss_qc = sum_m.loss_qc / nm;
      row.loss_pi = sum_m.loss_pi / nm;
      row.loss_alpha = sum_m.loss_alpha / nm;
      row.intervention_rate = teacher_steps / static_cast<double>(std::max<std::int64_t>(epoch_steps_done, 1));
      row.threshold = sratrl ? s.tau : 0.0;
      row.eta = sratrl ? sum_eta / std::max(n_phases, 1.0) : 0.0;
      row.rho_teacher = sum_m.rho_teacher / nm;
      row.teacher_share = sum_m.teacher_share / nm;
      row.shaping = sum_m.shaping / nm;
      row.takeovers_per_episode = takeovers / ne;
      row.train_crashes_teacher = s.crashes_teacher;
      row.train_crashes_student = row.train_crashes_total - s.crashes_teacher;
      row.train_cost_teacher = s.cost_teacher;
      row.train_cost_student = row.train_cost_total - s.cost_teacher;
      RequireFinite(s.epoch() + 1, {{"multiplier", row.multiplier}, {"temperature", row.temperature}}, {}, s.out);
      s.recorder.EpochEnd();
      const double wall = std::chrono::duration<double>(Clock::now() - epoch_start).count();
      s.files.CommitEpoch(row,
                          {wall, static_cast<double>(epoch_steps_done), env_time, static_cast<double>(grad_steps),
                           grad_time},
                          s.out, [&](torch::serialize::OutputArchive& a) { s.Save(a); }, *s.learner->actor());
      if (on_epoch) on_epoch(row, wall);
      epoch_start = Clock::now();
      env_time = grad_time = 0;
      grad_steps = 0;
      s.tally.StartEpoch();
      teacher_steps = takeovers = sum_eta = n_phases = 0;
      epoch_steps_done = 0;
      sum_m = {};
      n_m = 0;
    }
  }
}

}  // namespace sratrl::rl
