#include "sratrl/rl/trainer.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <tuple>
#include <nlohmann/json.hpp>

#include "sratrl/core/atomic_file.h"
#include "sratrl/core/check.h"
#include "sratrl/env/highway_env.h"
#include "sratrl/rl/off_policy_method.h"
#include "sratrl/rl/policy_io.h"
#include "run_files.h"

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
    bool ok = true, ended = false;
    int parsed = 0;
    // Columns are only ever appended: a row of an earlier version ends early, and its later columns read as NaN
    // (not measured then).
    auto next = [&](double& field) {
      if (!ok) return;
      if (ended || !std::getline(cells, cell, ',')) {
        ended = true;
        field = std::nan("");
        return;
      }
      char* end = nullptr;
      field = std::strtod(cell.c_str(), &end);
      ok = end != cell.c_str() && *end == '\0';
      parsed += ok ? 1 : 0;
    };
#define SRATRL_EPOCH_PARSE(name) next(r.name);
    SRATRL_EPOCH_COLUMNS(SRATRL_EPOCH_PARSE)
#undef SRATRL_EPOCH_PARSE
    if (parsed < kEpochColumnsMin) ok = false;
    if (!ok || std::getline(cells, cell, ',')) throw InputError("malformed metrics row '" + line + "'");
    out.push_back(r);
  }
  return out;
}

namespace {

/// What one epoch sums (an epoch always starts right after a checkpoint, so none of it is state).
struct EpochSums {
  double env_s = 0, grad_s = 0;
  std::int64_t grad_steps = 0, steps = 0;
  double teacher_steps = 0, takeovers = 0;
  UpdateMetrics m;
  std::int64_t updates = 0;

  void Add(const UpdateMetrics& u) {
    m.loss_q += u.loss_q;
    m.loss_qc += u.loss_qc;
    m.loss_pi += u.loss_pi;
    m.loss_alpha += u.loss_alpha;
    m.entropy += u.entropy;
    m.cost_estimate += u.cost_estimate;
    m.teacher_share += u.teacher_share;
    m.rho_teacher += u.rho_teacher;
    m.shaping += u.shaping;
    m.q_mean += u.q_mean;
    ++updates;
  }
  /// The row's means over this epoch's gradient steps and its steps.
  void FillRow(EpochRow& row) const {
    const auto n = static_cast<double>(std::max<std::int64_t>(updates, 1));
    row.entropy = m.entropy / n;
    row.cost_estimate = m.cost_estimate / n;
    row.loss_q = m.loss_q / n;
    row.loss_qc = m.loss_qc / n;
    row.loss_pi = m.loss_pi / n;
    row.loss_alpha = m.loss_alpha / n;
    row.rho_teacher = m.rho_teacher / n;
    row.teacher_share = m.teacher_share / n;
    row.shaping = m.shaping / n;
    row.q_mean = updates > 0 ? m.q_mean / n : std::nan("");
    row.intervention_rate = teacher_steps / static_cast<double>(std::max<std::int64_t>(steps, 1));
  }
};

}  // namespace

struct OffPolicyTrainer::State {
  State(const env::EnvConfig& ec, const TrainConfig& c, std::string dir, std::unique_ptr<OffPolicyMethod> m)
      : env_config(ec),
        method(std::move(m)),
        cfg(Resolve(c, ec, *method)),
        out(std::move(dir)),
        env(ec),
        eval_env(ec),
        buffer(c.buffer_capacity, env.obs_size()),
        teacher_buffer(method->SeparateTeacherReplay() ? c.buffer_capacity : 1, env.obs_size()),
        replay_rng(DeriveSeed(c.seed, 0x5e9a)),
        teacher_rng(DeriveSeed(c.seed, 0x7eac)),
        window(cfg.sratrl.window_epochs),
        episode_window(cfg.sac.Multiplier().episode_window) {
    learner = std::make_unique<SacLag>(cfg.sac, DeriveSeed(c.seed, 0x1ea7));
    method->Attach(*learner, env.obs_size());
    obs.resize(static_cast<std::size_t>(env.obs_size()));
    next_obs.resize(obs.size());
  }

  static TrainConfig Resolve(TrainConfig c, const env::EnvConfig& ec, const OffPolicyMethod& method) {
    const env::HighwayEnv probe(ec);
    c.sac.obs_dim = probe.obs_size();
    c.sac.num_actions = env::kNumActions;
    c.sac.episode_steps = probe.max_episode_steps();
    std::tie(c.sac.reward_min, c.sac.reward_max) = probe.reward_range();
    c.sac.use_cost = Info(c.method).uses_cost;
    method.ConfigureLearner(c, c.sac);
    return c;
  }

  // train.json: the full training configuration.
  [[nodiscard]] nlohmann::json TrainJson() const {
    const SacLagConfig& q = cfg.sac;
    const MethodInfo& info = Info(cfg.method);
    nlohmann::json j = CommonTrainJson(std::string(info.name), cfg, q.hidden);
    j.update({{"teacher", cfg.teacher},
              {"teacher_digest", info.needs_teacher ? TeacherDigest(cfg.teacher, info.teacher_checkpoint) : ""},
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
              {"lagrange_mode", LagrangeModeName(q.lagrange_mode)},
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
              {"engine", EngineName(q.engine)},
              {"parallel_critics", q.parallel_critics},
              {"cost_horizon", q.episodic_cost ? "episode" : "bootstrap"}});
    method->AddTrainJson(cfg, j);
    return j;
  }

  static void WriteBuffer(torch::serialize::OutputArchive& a, const std::string& name, const ReplayBuffer& b) {
    const auto state = b.State();
    for (std::size_t k = 0; k < state.size(); ++k) a.write(name + "_" + std::to_string(k), state[k]);
    a.write(name + "_meta", torch::tensor({b.size(), b.next()}, torch::kInt64));
  }
  static void ReadBuffer(torch::serialize::InputArchive& a, const std::string& name, ReplayBuffer& b) {
    std::vector<torch::Tensor> state(8);
    for (std::size_t k = 0; k < state.size(); ++k) a.read(name + "_" + std::to_string(k), state[k]);
    // Absent in checkpoints written before the time column (8) and before the proposal column (9).
    for (const int k : {8, 9}) {
      torch::Tensor column;
      if (!a.try_read(name + "_" + std::to_string(k), column)) break;
      state.push_back(column);
    }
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
    GuidanceState g = driven;
    method->Save(g);
    a.write("guidance", DoublesTensor(g.ToVector()));
    if (const std::vector<double> own = method->OwnState(); !own.empty()) a.write("method_state", DoublesTensor(own));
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
    driven = GuidanceState::FromVector(TensorDoubles(ReadTensor(a, "guidance")));
    method->Load(driven);
    if (!method->OwnState().empty()) method->SetOwnState(FiniteDoubles(ReadTensor(a, "method_state"), "method's state"));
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

  /// One environment step: who acts, the replay row, the episode's bookkeeping.
  void EnvStep(EpochSums& sums) {
    const Choice d = method->Act(obs.data(), *learner, teacher_rng);
    const env::StepResult r = env.Step(d.action, next_obs.data());
    recorder.Step(env, d.action, r, d.by_teacher);
    const LearnedSignal learned = method->Learned(d, r);
    ReplayBuffer& target = d.by_teacher && method->SeparateTeacherReplay() ? teacher_buffer : buffer;
    target.Add({.obs = obs.data(),
                .action = d.action,
                .reward = learned.reward,
                .cost = learned.cost,
                .next_obs = next_obs.data(),
                .terminal = r.terminated,
                .by_teacher = d.by_teacher,
                .time = static_cast<double>(tally.current.steps) / static_cast<double>(cfg.sac.episode_steps),
                .teacher_logp = d.teacher_logp,
                .proposal = d.proposal});
    window.Push(d.by_teacher);
    method->Observe(r);
    if (d.by_teacher) {
      if (driven.episode_first_teacher < 0) driven.episode_first_teacher = static_cast<double>(tally.current.steps);
      ++driven.episode_teacher_steps;
      driven.episode_teacher_cost += r.cost;
      driven.cost_teacher += r.cost;
      ++sums.teacher_steps;
    }
    if (d.takeover_start) ++driven.episode_takeovers;
    tally.Step(r);  // training metrics are the task's own reward and cost, for every method
    obs.swap(next_obs);
    ++t;
    ++sums.steps;
    if (r.terminated || r.truncated) EpisodeEnd(r.info.crashed && d.by_teacher, r.info.crashed, sums);
  }

  void EpisodeEnd(bool teacher_crashed, bool crashed, EpochSums& sums) {
    const EpisodeStats e = tally.EpisodeEnd(crashed, t,
                                            {driven.episode_teacher_steps, driven.episode_first_teacher,
                                             driven.episode_teacher_cost, driven.episode_takeovers},
                                            files.episodes_csv);
    driven.crashes_teacher += teacher_crashed ? 1 : 0;
    sums.takeovers += driven.episode_takeovers;
    episode_window.Push(method->EpisodeConstraint(e.cost, driven.episode_takeovers));
    if (learner->multiplier().config().cadence == LagrangeCadence::kEpisodeEnd) {
      learner->multiplier().Update(episode_window.Mean());
    }
    method->EpisodeEnd();
    driven.episode_teacher_steps = driven.episode_teacher_cost = driven.episode_takeovers = 0;
    driven.episode_first_teacher = -1;
    recorder.EpisodeEnd(epoch());
    env.Reset(std::nullopt, obs.data());
    recorder.EpisodeStart(env, epoch());
  }

  /// A phase of cfg.updates_per_phase gradient steps.
  void UpdatePhase(EpochSums& sums) {
    method->BeginPhase(window);
    for (std::int64_t k = 0; k < cfg.updates_per_phase; ++k) {
      sums.Add(learner->Update(method->Sample(buffer, teacher_buffer, cfg.batch, replay_rng)));
    }
    if (learner->multiplier().config().cadence == LagrangeCadence::kUpdatePhase) {
      learner->multiplier().Update(episode_window.Mean());
    }
    // Before the next action is drawn from a policy the phase may have broken (the running sums turn NaN too).
    RequireFinite(epoch() + 1,
                  {{"loss_q", sums.m.loss_q}, {"loss_qc", sums.m.loss_qc}, {"loss_pi", sums.m.loss_pi},
                   {"loss_alpha", sums.m.loss_alpha}, {"multiplier", learner->beta()},
                   {"temperature", learner->alpha()}},
                  Modules(), out);
    sums.grad_steps += cfg.updates_per_phase;
  }

  /// The epoch's end: the method adapts, the student is evaluated, the row and the checkpoint are committed; returns
  /// the row and the epoch's wall time from `start`.
  std::pair<EpochRow, double> EndEpoch(const EpochSums& sums, std::chrono::steady_clock::time_point start) {
    window.EndEpoch();
    const Evaluation ev =
        Evaluate(eval_env, [&](const float* o) { return static_cast<int>(learner->Act(o, true)); }, cfg.eval_episodes);
    EpochRow row;
    tally.FillRow(row, files.epochs.size() + 1, t, ev);
    sums.FillRow(row);
    method->EndEpoch(window, row);
    row.multiplier = learner->beta();
    row.temperature = learner->alpha();
    row.takeovers_per_episode = sums.takeovers / static_cast<double>(std::max<std::int64_t>(tally.finished, 1));
    row.train_crashes_teacher = driven.crashes_teacher;
    row.train_crashes_student = row.train_crashes_total - driven.crashes_teacher;
    row.train_cost_teacher = driven.cost_teacher;
    row.train_cost_student = row.train_cost_total - driven.cost_teacher;
    RequireFinite(epoch() + 1, {{"multiplier", row.multiplier}, {"temperature", row.temperature}}, {}, out);
    recorder.EpochEnd();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    files.CommitEpoch(row,
                      {wall, static_cast<double>(sums.steps), sums.env_s, static_cast<double>(sums.grad_steps),
                       sums.grad_s},
                      out, [&](torch::serialize::OutputArchive& a) { Save(a); }, *learner->actor());
    tally.StartEpoch();
    return {row, wall};
  }

  env::EnvConfig env_config;
  std::unique_ptr<OffPolicyMethod> method;
  TrainConfig cfg;
  std::string out;
  env::HighwayEnv env, eval_env;
  ReplayBuffer buffer, teacher_buffer;  // SeparateTeacherReplay: D^S and D^T; else `buffer` only
  Pcg64 replay_rng, teacher_rng;
  std::unique_ptr<SacLag> learner;
  InterventionWindow window;  // r-hat: the teacher's share of the steps of the last epochs
  RecentMean episode_window;  // the multiplier's estimate when it is an episode mean (mode B, EGPO)
  GuidanceState driven;       // who drove: this episode's teacher steps, the run's teacher totals
  std::vector<float> obs, next_obs;
  std::int64_t t = 0;
  EpisodeTally tally;
  RunRows files;  // metrics, episodes and timing rows
  TrainingRecorder recorder{out, cfg.record_every_epochs};
  [[nodiscard]] std::int64_t epoch() const { return static_cast<std::int64_t>(files.epochs.size()); }
};

OffPolicyTrainer::OffPolicyTrainer(const env::EnvConfig& env_config, const TrainConfig& config, std::string out_dir)
    : OffPolicyTrainer(env_config, config, std::move(out_dir), nullptr) {}

OffPolicyTrainer::OffPolicyTrainer(const env::EnvConfig& env_config, const TrainConfig& config, std::string out_dir,
                                   std::unique_ptr<OffPolicyMethod> method) {
  const MethodInfo& info = Info(config.method);
  if (info.trainer != TrainerKind::kOffPolicy) {
    throw InputError(fmt::format("'{}' is not an off-policy method", info.name));
  }
  if (info.needs_teacher && config.teacher.empty()) {
    throw InputError(fmt::format("--algo {} needs --teacher RUN_DIR", info.name));
  }
  if (info.needs_teacher && !std::filesystem::exists(config.teacher + "/train.json")) {
    throw InputError("--teacher '" + config.teacher + "' is not a run directory (no train.json)");
  }
  if (config.epoch_steps <= 0 || config.update_every <= 0 || config.batch <= 0 || config.total_steps <= 0) {
    throw InputError("steps, epoch, update cadence and batch must be positive");
  }
  s_ = std::make_unique<State>(env_config, config, std::move(out_dir),
                               method ? std::move(method) : MakeOffPolicyMethod(config));
}

OffPolicyTrainer::~OffPolicyTrainer() = default;

const std::vector<EpochRow>& OffPolicyTrainer::rows() const { return s_->files.epochs; }
SacLag& OffPolicyTrainer::learner() { return *s_->learner; }

void OffPolicyTrainer::Run(bool resume, const EpochCallback& on_epoch) {
  State& s = *s_;
  torch::set_num_threads(s.cfg.torch_threads);
  const RunStart run_start = WriteOrCheckRunFiles(s.out, s.env_config, s.TrainJson(), resume);
  if (run_start.resume) {
    s.files.Resume(s.out, [&](torch::serialize::InputArchive& a) { return s.Load(a); }, *s.learner->actor(),
                   s.cfg.total_steps);
  } else {
    s.env.Reset(s.cfg.seed, s.obs.data());
    s.recorder.EpisodeStart(s.env, s.epoch());
  }
  const TrainConfig& c = s.cfg;
  using Clock = std::chrono::steady_clock;
  auto epoch_start = Clock::now();
  EpochSums sums;
  while (s.t < c.total_steps) {
    const auto t0 = Clock::now();
    s.EnvStep(sums);
    sums.env_s += std::chrono::duration<double>(Clock::now() - t0).count();
    if (s.t % c.update_every == 0 && s.t >= c.update_after) {
      const auto g0 = Clock::now();
      s.UpdatePhase(sums);
      sums.grad_s += std::chrono::duration<double>(Clock::now() - g0).count();
    }
    if (s.t % c.epoch_steps == 0 || s.t == c.total_steps) {
      const auto [row, wall] = s.EndEpoch(sums, epoch_start);
      if (on_epoch) on_epoch(row, wall);
      epoch_start = Clock::now();
      sums = {};
    }
  }
}

}  // namespace sratrl::rl
