#include "sratrl/rl/trainer.h"

#include <fmt/format.h>

#include <bit>
#include <deque>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "sratrl/core/atomic_file.h"
#include "sratrl/core/check.h"
#include "sratrl/env/highway_env.h"

namespace sratrl::rl {
namespace {

constexpr std::uint64_t kEvalSeedBase = 1000000000ULL;  // evaluation episodes never share seeds with training
constexpr std::size_t kEpisodeWindow = 10;              // mode B: mean cost of the last 10 episodes

struct EpisodeStats {
  double ret = 0, cost = 0, speed_sum = 0;
  std::int64_t steps = 0;
};

struct Evaluation {
  double ret = 0, cost = 0, crash = 0, velocity = 0;
};

Evaluation Evaluate(env::HighwayEnv& e, SacLag& learner, int episodes) {
  Evaluation out;
  std::vector<float> obs(static_cast<std::size_t>(e.obs_size()));
  for (int k = 0; k < episodes; ++k) {
    e.Reset(kEvalSeedBase + static_cast<std::uint64_t>(k), obs.data());
    EpisodeStats st;
    env::StepResult r;
    do {
      r = e.Step(static_cast<int>(learner.Act(obs.data(), /*greedy=*/true)), obs.data());
      st.ret += r.reward;
      st.cost += r.cost;
      st.speed_sum += r.info.speed;
      ++st.steps;
    } while (!r.terminated && !r.truncated);
    out.ret += st.ret;
    out.cost += st.cost;
    out.crash += r.info.crashed ? 1 : 0;
    out.velocity += st.speed_sum / static_cast<double>(st.steps);
  }
  const double n = std::max(episodes, 1);
  return {out.ret / n, out.cost / n, out.crash / n, out.velocity / n};
}

torch::Tensor DoublesTensor(const std::vector<double>& v) {
  return torch::from_blob(const_cast<double*>(v.data()), {static_cast<std::int64_t>(v.size())}, torch::kFloat64)
      .clone();
}

std::vector<double> TensorDoubles(const torch::Tensor& t) {
  const torch::Tensor c = t.contiguous().to(torch::kFloat64);
  return {c.data_ptr<double>(), c.data_ptr<double>() + c.numel()};
}

}  // namespace

std::string EpochCsvHeader() {
  return "epoch,env_steps,episodes,avg_return,avg_cost,crash_ratio,avg_velocity,eval_return,eval_cost,"
         "eval_crash_ratio,eval_velocity,multiplier,temperature,entropy,cost_estimate,loss_q,loss_qc,loss_pi,"
         "loss_alpha,train_crashes_total,train_cost_total\n";
}

std::string EpochCsvLine(const EpochRow& r) {
  return fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", r.epoch, r.env_steps,
                     r.episodes, r.avg_return, r.avg_cost, r.crash_ratio, r.avg_velocity, r.eval_return, r.eval_cost,
                     r.eval_crash_ratio, r.eval_velocity, r.multiplier, r.temperature, r.entropy, r.cost_estimate,
                     r.loss_q, r.loss_qc, r.loss_pi, r.loss_alpha, r.train_crashes_total, r.train_cost_total);
}

struct Trainer::State {
  State(const env::EnvConfig& ec, const TrainConfig& c, std::string dir)
      : env_config(ec),
        cfg(c),
        out(std::move(dir)),
        env(ec),
        eval_env(ec),
        buffer(c.buffer_capacity, env.obs_size()),
        replay_rng(DeriveSeed(c.seed, 0x5e9a)) {
    cfg.sac.obs_dim = env.obs_size();
    cfg.sac.num_actions = env::kNumActions;
    cfg.sac.episode_steps = env.max_episode_steps();
    cfg.sac.use_cost = cfg.algo == "sac-lag";
    learner = std::make_unique<SacLag>(cfg.sac, DeriveSeed(c.seed, 0x1ea7));
    obs.resize(static_cast<std::size_t>(env.obs_size()));
    next_obs.resize(obs.size());
  }

  void WriteRunFiles() const {
    std::filesystem::create_directories(out);
    WriteFileAtomic(out + "/config.toml", env::ToToml(env_config));
    const nlohmann::json j = {{"version", SRATRL_VERSION},
                              {"algo", cfg.algo},
                              {"seed", cfg.seed},
                              {"total_steps", cfg.total_steps},
                              {"epoch_steps", cfg.epoch_steps},
                              {"update_every", cfg.update_every},
                              {"updates_per_phase", cfg.updates_per_phase},
                              {"update_after", cfg.update_after},
                              {"batch", cfg.batch},
                              {"buffer_capacity", cfg.buffer_capacity},
                              {"eval_episodes", cfg.eval_episodes},
                              {"torch_threads", cfg.torch_threads},
                              {"hidden", cfg.sac.hidden},
                              {"gamma", cfg.sac.gamma},
                              {"lr_actor", cfg.sac.lr_actor},
                              {"lr_critic", cfg.sac.lr_critic},
                              {"lr_cost_critic", cfg.sac.lr_cost_critic},
                              {"lr_alpha", cfg.sac.lr_alpha},
                              {"lr_beta", cfg.sac.lr_beta},
                              {"polyak", cfg.sac.polyak},
                              {"target_entropy_scale", cfg.sac.target_entropy_scale},
                              {"lagrange_mode", cfg.sac.lagrange_mode},
                              {"cost_limit", cfg.sac.cost_limit},
                              {"q_budget", cfg.sac.QBudget()},
                              {"episode_steps", cfg.sac.episode_steps}};
    WriteFileAtomic(out + "/train.json", j.dump(2) + "\n");
  }

  void SaveCheckpoint() const {
    torch::serialize::OutputArchive a;
    torch::serialize::OutputArchive learner_archive;
    learner->Save(learner_archive);
    a.write("learner", learner_archive);
    const auto buf = buffer.State();
    for (std::size_t k = 0; k < buf.size(); ++k) a.write("buffer_" + std::to_string(k), buf[k]);
    a.write("buffer_meta", torch::tensor({buffer.size(), buffer.next()}, torch::kInt64));
    a.write("env_state", DoublesTensor(env.GetState()));
    a.write("obs",
            torch::from_blob(const_cast<float*>(obs.data()), {static_cast<std::int64_t>(obs.size())}, torch::kFloat32)
                .clone());
    std::vector<double> counters = {static_cast<double>(t),
                                    static_cast<double>(episodes),
                                    current.ret,
                                    current.cost,
                                    current.speed_sum,
                                    static_cast<double>(current.steps),
                                    static_cast<double>(crashes_total),
                                    cost_total};
    a.write("counters", DoublesTensor(counters));
    std::vector<double> rng_words;
    for (const std::uint64_t w : replay_rng.GetState()) rng_words.push_back(std::bit_cast<double>(w));
    a.write("replay_rng", DoublesTensor(rng_words));
    a.write("recent_costs", DoublesTensor(std::vector<double>(recent_costs.begin(), recent_costs.end())));
    std::string csv;
    for (const EpochRow& r : rows) csv += EpochCsvLine(r);
    a.write("rows", c10::IValue(csv));
    const std::string path = out + "/checkpoint.pt", tmp = path + ".tmp";
    a.save_to(tmp);
    std::filesystem::rename(tmp, path);
  }

  void LoadCheckpoint() {
    const std::string path = out + "/checkpoint.pt";
    if (!std::filesystem::exists(path)) throw InputError("--resume: no checkpoint in '" + out + "'");
    try {
      torch::serialize::InputArchive a;
      a.load_from(path);
      torch::serialize::InputArchive learner_archive;
      a.read("learner", learner_archive);
      learner->Load(learner_archive);
      std::vector<torch::Tensor> buf(7);
      for (std::size_t k = 0; k < buf.size(); ++k) a.read("buffer_" + std::to_string(k), buf[k]);
      torch::Tensor meta;
      a.read("buffer_meta", meta);
      buffer.LoadState(buf, meta[0].item<std::int64_t>(), meta[1].item<std::int64_t>());
      // A fresh tensor for every read: reading into a defined tensor would try to resize its storage.
      auto read = [&](const char* key) {
        torch::Tensor value;
        a.read(key, value);
        return value;
      };
      torch::Tensor tensor = read("env_state");
      env.SetState(TensorDoubles(tensor));
      tensor = read("obs");
      std::copy(tensor.data_ptr<float>(), tensor.data_ptr<float>() + tensor.numel(), obs.begin());
      tensor = read("counters");
      const std::vector<double> c = TensorDoubles(tensor);
      t = static_cast<std::int64_t>(c.at(0));
      episodes = static_cast<std::int64_t>(c.at(1));
      current = {c.at(2), c.at(3), c.at(4), static_cast<std::int64_t>(c.at(5))};
      crashes_total = static_cast<std::int64_t>(c.at(6));
      cost_total = c.at(7);
      tensor = read("replay_rng");
      const std::vector<double> w = TensorDoubles(tensor);
      std::array<std::uint64_t, 6> words{};
      for (std::size_t k = 0; k < words.size(); ++k) words[k] = std::bit_cast<std::uint64_t>(w.at(k));
      replay_rng.SetState(words);
      tensor = read("recent_costs");
      const std::vector<double> rc = TensorDoubles(tensor);
      recent_costs.assign(rc.begin(), rc.end());
      c10::IValue csv;
      a.read("rows", csv);
      rows = ParseRows(csv.toStringRef());
    } catch (const InputError&) {
      throw;
    } catch (const std::exception& e) {
      throw InputError("corrupt checkpoint '" + path + "': " + e.what());
    }
  }

  static std::vector<EpochRow> ParseRows(const std::string& csv) {
    std::vector<EpochRow> out;
    std::size_t pos = 0;
    while (pos < csv.size()) {
      const std::size_t end = csv.find('\n', pos);
      const std::string line = csv.substr(pos, end - pos);
      pos = end == std::string::npos ? csv.size() : end + 1;
      std::vector<double> v;
      std::size_t p = 0;
      while (p <= line.size()) {
        const std::size_t q = line.find(',', p);
        v.push_back(std::stod(line.substr(p, q - p)));
        if (q == std::string::npos) break;
        p = q + 1;
      }
      if (v.size() != 21) throw InputError("corrupt checkpoint: bad metrics row");
      EpochRow r;
      r.epoch = static_cast<std::int64_t>(v[0]);
      r.env_steps = static_cast<std::int64_t>(v[1]);
      r.episodes = static_cast<std::int64_t>(v[2]);
      double* d[] = {&r.avg_return,  &r.avg_cost,    &r.crash_ratio,      &r.avg_velocity,
                     &r.eval_return, &r.eval_cost,   &r.eval_crash_ratio, &r.eval_velocity,
                     &r.multiplier,  &r.temperature, &r.entropy,          &r.cost_estimate,
                     &r.loss_q,      &r.loss_qc,     &r.loss_pi,          &r.loss_alpha};
      for (std::size_t k = 0; k < 16; ++k) *d[k] = v[3 + k];
      r.train_crashes_total = static_cast<std::int64_t>(v[19]);
      r.train_cost_total = v[20];
      out.push_back(r);
    }
    return out;
  }

  void WriteCsv() const {
    std::string csv = EpochCsvHeader();
    for (const EpochRow& r : rows) csv += EpochCsvLine(r);
    WriteFileAtomic(out + "/metrics.csv", csv);
  }

  env::EnvConfig env_config;
  TrainConfig cfg;
  std::string out;
  env::HighwayEnv env, eval_env;
  ReplayBuffer buffer;
  Pcg64 replay_rng;
  std::unique_ptr<SacLag> learner;
  std::vector<float> obs, next_obs;
  std::int64_t t = 0, episodes = 0, crashes_total = 0;
  double cost_total = 0;
  EpisodeStats current;
  std::deque<double> recent_costs;
  std::vector<EpochRow> rows;
  std::string timing_csv;
};

Trainer::Trainer(const env::EnvConfig& env_config, const TrainConfig& config, std::string out_dir)
    : s_(std::make_unique<State>(env_config, config, std::move(out_dir))) {
  if (config.algo != "sac-lag" && config.algo != "sac") throw InputError("unknown algorithm '" + config.algo + "'");
  if (config.epoch_steps <= 0 || config.update_every <= 0 || config.batch <= 0 || config.total_steps <= 0) {
    throw InputError("steps, epoch, update cadence and batch must be positive");
  }
}

Trainer::~Trainer() = default;

const std::vector<EpochRow>& Trainer::rows() const { return s_->rows; }
SacLag& Trainer::learner() { return *s_->learner; }

void Trainer::Run(bool resume, const std::function<void(const EpochRow&, double)>& on_epoch) {
  State& s = *s_;
  torch::set_num_threads(s.cfg.torch_threads);
  if (resume) {
    s.LoadCheckpoint();
  } else {
    s.WriteRunFiles();
    s.env.Reset(s.cfg.seed, s.obs.data());
  }
  const TrainConfig& c = s.cfg;
  using Clock = std::chrono::steady_clock;
  auto epoch_start = Clock::now();
  double env_time = 0, grad_time = 0;
  std::int64_t grad_steps = 0;
  // Per-epoch accumulators (an epoch always starts right after a checkpoint, so none are saved).
  double sum_ret = 0, sum_cost = 0, sum_vel = 0, crashes = 0;
  std::int64_t epoch_episodes = 0;
  UpdateMetrics sum_m;
  std::int64_t n_m = 0;
  while (s.t < c.total_steps) {
    const auto t0 = Clock::now();
    const int action = static_cast<int>(s.learner->Act(s.obs.data(), false));
    const env::StepResult r = s.env.Step(action, s.next_obs.data());
    s.buffer.Add(s.obs.data(), action, r.reward, r.cost, s.next_obs.data(), r.terminated);
    s.current.ret += r.reward;
    s.current.cost += r.cost;
    s.current.speed_sum += r.info.speed;
    ++s.current.steps;
    s.obs.swap(s.next_obs);
    ++s.t;
    if (r.terminated || r.truncated) {
      ++s.episodes;
      ++epoch_episodes;
      sum_ret += s.current.ret;
      sum_cost += s.current.cost;
      sum_vel += s.current.speed_sum / static_cast<double>(s.current.steps);
      crashes += r.info.crashed ? 1 : 0;
      s.crashes_total += r.info.crashed ? 1 : 0;
      s.cost_total += s.current.cost;
      s.recent_costs.push_back(s.current.cost);
      if (s.recent_costs.size() > kEpisodeWindow) s.recent_costs.pop_front();
      s.current = {};
      s.env.Reset(std::nullopt, s.obs.data());
    }
    env_time += std::chrono::duration<double>(Clock::now() - t0).count();
    if (s.t % c.update_every == 0 && s.t >= c.update_after) {
      const auto g0 = Clock::now();
      for (std::int64_t k = 0; k < c.updates_per_phase; ++k) {
        const UpdateMetrics m = s.learner->Update(s.buffer.Sample(c.batch, s.replay_rng));
        sum_m.loss_q += m.loss_q;
        sum_m.loss_qc += m.loss_qc;
        sum_m.loss_pi += m.loss_pi;
        sum_m.loss_alpha += m.loss_alpha;
        sum_m.entropy += m.entropy;
        sum_m.cost_estimate += m.cost_estimate;
        ++n_m;
      }
      if (!s.recent_costs.empty()) {
        double mean = 0;
        for (const double v : s.recent_costs) mean += v;
        s.learner->UpdateEpisodeMultiplier(mean / static_cast<double>(s.recent_costs.size()));
      }
      grad_steps += c.updates_per_phase;
      grad_time += std::chrono::duration<double>(Clock::now() - g0).count();
    }
    if (s.t % c.epoch_steps == 0 || s.t == c.total_steps) {
      const Evaluation ev = Evaluate(s.eval_env, *s.learner, c.eval_episodes);
      EpochRow row;
      row.epoch = static_cast<std::int64_t>(s.rows.size()) + 1;
      row.env_steps = s.t;
      row.episodes = s.episodes;
      const auto ne = static_cast<double>(std::max<std::int64_t>(epoch_episodes, 1));
      row.avg_return = sum_ret / ne;
      row.avg_cost = sum_cost / ne;
      row.crash_ratio = crashes / ne;
      row.avg_velocity = sum_vel / ne;
      row.eval_return = ev.ret;
      row.eval_cost = ev.cost;
      row.eval_crash_ratio = ev.crash;
      row.eval_velocity = ev.velocity;
      row.multiplier = s.learner->beta();
      row.temperature = s.learner->alpha();
      const auto nm = static_cast<double>(std::max<std::int64_t>(n_m, 1));
      row.entropy = sum_m.entropy / nm;
      row.cost_estimate = sum_m.cost_estimate / nm;
      row.loss_q = sum_m.loss_q / nm;
      row.loss_qc = sum_m.loss_qc / nm;
      row.loss_pi = sum_m.loss_pi / nm;
      row.loss_alpha = sum_m.loss_alpha / nm;
      row.train_crashes_total = s.crashes_total;
      row.train_cost_total = s.cost_total;
      s.rows.push_back(row);
      s.WriteCsv();
      const double wall = std::chrono::duration<double>(Clock::now() - epoch_start).count();
      s.timing_csv += fmt::format("{},{},{},{}\n", row.epoch, wall,
                                  env_time > 0 ? static_cast<double>(c.epoch_steps) / env_time : 0.0,
                                  grad_time > 0 ? static_cast<double>(grad_steps) / grad_time : 0.0);
      WriteFileAtomic(s.out + "/timing.csv", "epoch,wall_s,env_steps_per_s,grad_steps_per_s\n" + s.timing_csv);
      s.SaveCheckpoint();
      if (on_epoch) on_epoch(row, wall);
      epoch_start = Clock::now();
      env_time = grad_time = 0;
      grad_steps = 0;
      sum_ret = sum_cost = sum_vel = crashes = 0;
      epoch_episodes = 0;
      sum_m = {};
      n_m = 0;
    }
  }
}

}  // namespace sratrl::rl
