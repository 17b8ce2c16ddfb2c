#include "run_files.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "sratrl/core/atomic_file.h"
#include "sratrl/core/check.h"

namespace sratrl::rl {

RunLock::RunLock(const std::string& out) {
  fd_ = ::open((out + "/.lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw InputError(fmt::format("cannot open '{}/.lock': {}", out, std::strerror(errno)));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd_);
    throw InputError(fmt::format("'{}' is being trained by another process (it holds '{}/.lock'): wait for it to "
                                 "end, or train into another --out",
                                 out, out));
  }
}

RunLock::~RunLock() {
  if (fd_ >= 0) ::close(fd_);
}

RunStart WriteOrCheckRunFiles(const std::string& out, const env::EnvConfig& env_config, const nlohmann::json& train,
                               bool resume) {
  if (resume && !std::filesystem::exists(out + "/checkpoint.pt") && std::filesystem::exists(out + "/train.json")) {
    // actor.pt, metrics.csv and episodes.csv are first written after the first checkpoint (RunRows::CommitEpoch),
    // so a folder holding one of them without checkpoint.pt is a finished run whose checkpoint was removed (every
    // published run): it is never retrained. Only a folder without them is provably in its first epoch.
    for (const char* kept : {"actor.pt", "metrics.csv", "episodes.csv"}) {
      if (std::filesystem::exists(out + "/" + kept)) {
        throw InputError(fmt::format(
            "--resume: '{}' has no checkpoint.pt but holds {}: it is a finished (or published) run, which --resume "
            "cannot continue and will not retrain; evaluate it as it is, or train into a new --out",
            out, kept));
      }
    }
    std::printf("# --resume: '%s' has no checkpoint yet (stopped in its first epoch): starting it afresh\n",
                out.c_str());
    std::fflush(stdout);
    resume = false;
  }
  if (!resume) {
    std::error_code ec;
    std::filesystem::create_directories(out, ec);
    if (ec) throw InputError(fmt::format("cannot create '{}': {}", out, ec.message()));
    RunLock lock(out);
    WriteFileAtomic(out + "/config.toml", env::ToToml(env_config));
    WriteFileAtomic(out + "/train.json", train.dump(2) + "\n");
    return {std::move(lock), false};
  }
  if (!std::filesystem::exists(out + "/checkpoint.pt")) throw InputError("--resume: no checkpoint in '" + out + "'");
  RunLock lock(out);
  std::vector<std::string> diffs;
  namespace fs = std::filesystem;
  if (fs::exists(out + "/train.json")) {  // (a run without it is checked by its checkpoint alone)
    nlohmann::json stored;
    try {
      stored = nlohmann::json::parse(ReadFile(out + "/train.json"));
    } catch (const nlohmann::json::exception& e) {
      throw InputError(fmt::format("--resume: '{}/train.json' is not valid JSON ({})", out, e.what()));
    }
    const std::function<void(const nlohmann::json&, const nlohmann::json&, const std::string&)> compare =
        [&](const nlohmann::json& a, const nlohmann::json& b, const std::string& prefix) {
          for (const auto& [key, value] : b.items()) {
            const std::string name = prefix + key;
            if (name == "version" || name == "total_steps" || name == "torch_threads" || name == "parallel_critics" ||
                name == "command" || name == "plan_changes" || !a.contains(key)) {
              continue;
            }
            if (a[key].is_object() && value.is_object()) {
              compare(a[key], value, name + ".");
            } else if (a[key] != value) {
              diffs.push_back(fmt::format("{} ({} -> {})", name, a[key].dump(), value.dump()));
            }
          }
        };
    if (!stored.is_object()) throw InputError(fmt::format("--resume: '{}/train.json' is not an object", out));
    compare(stored, train, "");
  }
  if (fs::exists(out + "/config.toml")) {
    const std::string path = out + "/config.toml";
    for (const std::string& d : env::ConfigDifferences(env::ParseEnvConfig(ReadFile(path), path), env_config)) {
      diffs.push_back("env " + d);
    }
  }
  if (!diffs.empty()) {
    std::string list;
    for (const std::string& d : diffs) list += (list.empty() ? "" : ", ") + d;
    throw InputError(fmt::format("--resume: '{}' was started with other settings: {}; resume with the run's own "
                                 "settings (its train.json and config.toml), or train into a new --out",
                                 out, list));
  }
  return {std::move(lock), true};
}

nlohmann::json CommonTrainJson(const std::string& algo, const TrainConfig& c, const std::vector<std::int64_t>& hidden) {
  return {{"version", SRATRL_VERSION},       {"algo", algo},
          {"seed", c.seed},                  {"total_steps", c.total_steps},
          {"epoch_steps", c.epoch_steps},    {"eval_episodes", c.eval_episodes},
          {"record_every_epochs", c.record_every_epochs}, {"torch_threads", c.torch_threads},
          {"hidden", hidden},                {"command", c.command}};
}

EpisodeStats EpisodeTally::EpisodeEnd(bool crashed, std::int64_t t, const TeacherColumns& teacher, std::string& episodes_csv) {
  const EpisodeStats e = current;
  ++episodes;
  ++finished;
  const double velocity = e.speed_sum / static_cast<double>(e.steps);
  sum_ret += e.ret;
  sum_cost += e.cost;
  sum_vel += velocity;
  crashes += crashed ? 1 : 0;
  crashes_total += crashed ? 1 : 0;
  cost_total += e.cost;
  episodes_csv += fmt::format("{},{},{},{},{},{},{},{},{},{},{}\n", episodes, t, e.ret, e.cost, crashed ? 1 : 0,
                              e.steps, velocity, teacher.steps, teacher.first_step, teacher.cost,
                              teacher.takeovers);
  current = {};
  return e;
}

void EpisodeTally::FillRow(EpochRow& row, std::size_t epoch, std::int64_t t, const Evaluation& ev) const {
  row.epoch = static_cast<double>(epoch);
  row.env_steps = static_cast<double>(t);
  row.episodes = static_cast<double>(episodes);
  const auto ne = static_cast<double>(std::max<std::int64_t>(finished, 1));
  row.avg_return = sum_ret / ne;
  row.avg_cost = sum_cost / ne;
  row.crash_ratio = crashes / ne;
  row.avg_velocity = sum_vel / ne;
  row.eval_return = ev.ret;
  row.eval_cost = ev.cost;
  row.eval_crash_ratio = ev.crash;
  row.eval_velocity = ev.velocity;
  row.train_crashes_total = static_cast<double>(crashes_total);
  row.train_cost_total = cost_total;
}

void EpisodeTally::SetState(const std::vector<double>& v) {
  if (v.size() != 7 && v.size() != 3) throw InputError("corrupt checkpoint: episode counters");
  const bool old = v.size() == 3;
  episodes = CountFromState(v[0], "the episode count");
  current = old ? EpisodeStats{} : EpisodeStats{v[1], v[2], v[3], CountFromState(v[4], "the episode's steps")};
  crashes_total = CountFromState(v[old ? 1 : 5], "the crash count");
  cost_total = v[old ? 2 : 6];
}

Evaluation Evaluate(env::HighwayEnv& e, const std::function<int(const float*)>& act, int episodes) {
  Evaluation out;
  std::vector<float> obs(static_cast<std::size_t>(e.obs_size()));
  for (int k = 0; k < episodes; ++k) {
    e.Reset(kEvalSeedBase + static_cast<std::uint64_t>(k), obs.data());
    EpisodeStats st;
    env::StepResult r;
    do {
      r = e.Step(act(obs.data()), obs.data());
      st.Add(r);
    } while (!r.terminated && !r.truncated);
    out.ret += st.ret;
    out.cost += st.cost;
    out.crash += r.info.crashed ? 1 : 0;
    out.velocity += st.speed_sum / static_cast<double>(st.steps);
  }
  const double n = std::max(episodes, 1);
  return {out.ret / n, out.cost / n, out.crash / n, out.velocity / n};
}

void TrainingRecorder::EpisodeStart(const env::HighwayEnv& e, std::int64_t epoch) {
  if (every_ <= 0 || recorded_ || rec_ || epoch % every_ != 0) return;
  rec_ = std::make_unique<env::EpisodeRecorder>(e);
  rec_->Record(e, -1, nullptr);
}

void TrainingRecorder::EpisodeEnd(std::int64_t epoch) {
  if (!rec_) return;
  WriteFileAtomic(out_ + "/train_episodes/epoch_" + std::to_string(epoch + 1) + ".json", rec_->Dump());
  rec_.reset();
  recorded_ = true;
}

void RequireFinite(std::int64_t epoch, std::initializer_list<std::pair<const char*, double>> values,
                   const NamedModules& modules, const std::string& out) {
  auto stop = [&](const std::string& what) {
    throw DivergedError(fmt::format("training diverged in epoch {}: {} is not finite; '{}' keeps the checkpoint of "
                                    "epoch {} (lower the learning rates and train a new run)",
                                    epoch, what, out, epoch - 1));
  };
  for (const auto& [name, v] : values) {
    if (!std::isfinite(v)) stop(fmt::format("{} ({})", name, v));
  }
  for (const auto& [name, m] : modules) {
    std::size_t k = 0;
    for (const torch::Tensor& p : m->parameters()) {
      if (!torch::isfinite(p).all().item<bool>()) stop(fmt::format("{} parameter tensor {}", name, k));
      ++k;
    }
  }
}

void RunRows::CommitEpoch(const EpochRow& row, const EpochTiming& timing, const std::string& out,
                 const std::function<void(torch::serialize::OutputArchive&)>& save, const torch::nn::Module& actor) {
  epochs.push_back(row);
  auto rate = [](double n, double s) { return s > 0 ? n / s : 0.0; };
  timing_csv += fmt::format("{},{},{},{}\n", row.epoch, timing.wall_s, rate(timing.env_steps, timing.env_s),
                            rate(timing.grad_steps, timing.grad_s));
  // timing.csv before the commit: a kill right after the commit would otherwise lose the epoch's wall time for
  // good (it is in no checkpoint); a row ahead of the checkpoint is dropped by Load and written again.
  WriteTiming(out);
  torch::serialize::OutputArchive a;
  save(a);
  Save(a);
  SaveArchiveAtomic(a, out + "/checkpoint.pt");
  Write(out, actor);
}

void RunRows::Resume(const std::string& out, const std::function<std::int64_t(torch::serialize::InputArchive&)>& load,
            const torch::nn::Module& actor, std::int64_t total_steps) {
  const std::string path = out + "/checkpoint.pt";
  if (!std::filesystem::exists(path)) throw InputError("--resume: no checkpoint in '" + out + "'");
  std::int64_t trained = 0;
  ReadArchive(path, [&](torch::serialize::InputArchive& a) {
    const std::int64_t t = trained = load(a);
    Load(a, out);
    const double rows_t = epochs.empty() ? 0.0 : epochs.back().env_steps;
    if (static_cast<double>(t) != rows_t) {
      throw InputError(fmt::format("corrupt checkpoint '{}': its step count {} is not its last metrics row's ({})",
                                   path, t, rows_t));
    }
  });
  RecordPlan(out, trained, total_steps);
  WriteTiming(out);
  Write(out, actor);
}

void RunRows::RecordPlan(const std::string& out, std::int64_t trained, std::int64_t total_steps) {
  if (trained > total_steps) {
    throw InputError(fmt::format("--resume --steps {}: '{}' has trained {} steps already (a run is not cut back; "
                                 "evaluate it as it is, or give --steps {} or more)",
                                 total_steps, out, trained, trained));
  }
  const std::string file = out + "/train.json";
  if (!std::filesystem::exists(file)) return;
  nlohmann::json j = nlohmann::json::parse(ReadFile(file));  // (parsed by WriteOrCheckRunFiles already)
  const std::int64_t before = j.value("total_steps", total_steps);
  if (before == total_steps) return;
  j["total_steps"] = total_steps;
  j["plan_changes"].push_back({{"at_steps", trained}, {"total_steps_before", before}, {"total_steps", total_steps},
                               {"version", SRATRL_VERSION}});
  WriteFileAtomic(file, j.dump(2) + "\n");
  std::printf("# --resume --steps %lld: the run's plan changes from %lld to %lld steps (train.json)\n",
              static_cast<long long>(total_steps), static_cast<long long>(before), static_cast<long long>(total_steps));
  std::fflush(stdout);
}

void RunRows::WriteTiming(const std::string& out) const {
  WriteFileAtomic(out + "/timing.csv", std::string(kTimingHeader) + "\n" + timing_csv);
}

void RunRows::Write(const std::string& out, const torch::nn::Module& actor) const {
  SavePolicyFile(actor, out);
  std::string csv = EpochCsvHeader();
  for (const EpochRow& r : epochs) csv += EpochCsvLine(r);
  WriteFileAtomic(out + "/metrics.csv", csv);
  WriteFileAtomic(out + "/episodes.csv",
                  "episode,env_steps,return,cost,crashed,steps,velocity,teacher_steps,first_teacher_step,"
                  "cost_teacher,takeovers\n" +
                      episodes_csv);
}

void RunRows::Save(torch::serialize::OutputArchive& a) const {
  std::string csv;
  for (const EpochRow& r : epochs) csv += EpochCsvLine(r);
  a.write("rows", c10::IValue(csv));
  a.write("episodes_csv", c10::IValue(episodes_csv));
}

void RunRows::Load(torch::serialize::InputArchive& a, const std::string& out) {
  c10::IValue csv;
  a.read("rows", csv);
  epochs = ParseEpochCsv(csv.toStringRef());
  a.read("episodes_csv", csv);
  episodes_csv = csv.toStringRef();
  timing_csv.clear();
  std::error_code ec;
  if (!std::filesystem::exists(out + "/timing.csv", ec)) return;
  std::istringstream in(ReadFile(out + "/timing.csv"));
  std::string line;
  std::getline(in, line);  // the header
  for (std::size_t k = 1; k <= epochs.size() && std::getline(in, line); ++k) {
    if (line.rfind(fmt::format("{},", k), 0) != 0) break;
    timing_csv += line + "\n";
  }
}

}  // namespace sratrl::rl
