// Pieces shared by the training loops (SAC family and PPO): per-epoch greedy evaluation, flat tensors for
// checkpoint state. Private to the rl library.
#pragma once

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <array>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include "sratrl/core/atomic_file.h"
#include "sratrl/core/check.h"
#include "sratrl/core/rng.h"
#include "sratrl/env/episode_json.h"
#include "sratrl/env/highway_env.h"
#include "sratrl/rl/trainer.h"

namespace sratrl::rl {

/// Holds OUT/.lock (flock; the kernel releases it when the process ends, killed or not) while a run trains, so that
/// a second process training into the same folder is refused instead of interleaving its writes with the first's.
class RunLock {
 public:
  explicit RunLock(const std::string& out) {
    fd_ = ::open((out + "/.lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw InputError(fmt::format("cannot open '{}/.lock': {}", out, std::strerror(errno)));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd_);
      throw InputError(fmt::format("'{}' is being trained by another process (it holds '{}/.lock'): wait for it to "
                                   "end, or train into another --out",
                                   out, out));
    }
  }
  RunLock(RunLock&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}
  RunLock(const RunLock&) = delete;
  RunLock& operator=(const RunLock&) = delete;
  RunLock& operator=(RunLock&&) = delete;
  ~RunLock() {
    if (fd_ >= 0) ::close(fd_);
  }

 private:
  int fd_ = -1;
};

/// The run's lock, and whether it resumes: a --resume of a run killed before its first checkpoint starts it afresh.
struct RunStart {
  RunLock lock;
  bool resume;
};

/// A new run writes config.toml and train.json; a resumed run must have been started with the same settings:
/// every key present in both the stored and the current files must agree, except the version and the step budget
/// (a run may be extended: RunFiles::Resume records the new plan), the thread count and parallel_critics (neither
/// changes a result). The refusal names every differing key with both values. Keys the stored file lacks (written
/// by an older version) are not compared. A --resume of a folder whose run has train.json but no checkpoint yet (it
/// was killed in its first epoch) starts it afresh: there is nothing to continue and nothing to keep.
/// The lock is taken before anything is read or written; the caller holds it while it trains.
[[nodiscard]] inline RunStart WriteOrCheckRunFiles(const std::string& out, const env::EnvConfig& env_config,
                                                   const nlohmann::json& train, bool resume) {
  if (resume && !std::filesystem::exists(out + "/checkpoint.pt") && std::filesystem::exists(out + "/train.json")) {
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

/// train.json's keys that every method has (each trainer adds its own).
inline nlohmann::json CommonTrainJson(const std::string& algo, const TrainConfig& c,
                                      const std::vector<std::int64_t>& hidden) {
  return {{"version", SRATRL_VERSION},       {"algo", algo},
          {"seed", c.seed},                  {"total_steps", c.total_steps},
          {"epoch_steps", c.epoch_steps},    {"eval_episodes", c.eval_episodes},
          {"record_every_epochs", c.record_every_epochs}, {"torch_threads", c.torch_threads},
          {"hidden", hidden},                {"command", c.command}};
}

constexpr std::uint64_t kEvalSeedBase = 1000000000ULL;  // evaluation episodes never share seeds with training

struct EpisodeStats {
  double ret = 0, cost = 0, speed_sum = 0;
  std::int64_t steps = 0;

  void Add(const env::StepResult& r) {
    ret += r.reward;
    cost += r.cost;
    speed_sum += r.info.speed;
    ++steps;
  }
};

struct Evaluation {
  double ret = 0, cost = 0, crash = 0, velocity = 0;
};

/// A count stored as a double in a checkpoint: refused unless a whole number in [0, 2^53] (a cast of NaN or of a
/// value beyond int64 would be undefined).
inline std::int64_t CountFromState(double v, const char* what) {
  if (!(v >= 0 && v <= 9007199254740992.0) || v != std::floor(v)) {
    throw InputError(fmt::format("corrupt checkpoint: {} is {}", what, v));
  }
  return static_cast<std::int64_t>(v);
}

/// Who drove a training episode, for its episodes.csv row (a method without a teacher: none of it).
struct TeacherColumns {
  double steps = 0, first_step = -1, cost = 0, takeovers = 0;
};

/// The training-episode bookkeeping of both loops: the running episode and the run's totals (checkpoint state), and
/// the sums of the episodes finished in this epoch (an epoch starts right after a commit, so they are not state).
struct EpisodeTally {
  EpisodeStats current;
  std::int64_t episodes = 0, crashes_total = 0;
  double cost_total = 0;
  double sum_ret = 0, sum_cost = 0, sum_vel = 0, crashes = 0;
  std::int64_t finished = 0;  // in this epoch

  void Step(const env::StepResult& r) { current.Add(r); }
  /// Ends the running episode at training step `t`, adds its episodes.csv row to `episodes_csv`; returns it.
  EpisodeStats EpisodeEnd(bool crashed, std::int64_t t, const TeacherColumns& teacher, std::string& episodes_csv) {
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
  /// The row's columns that every method has: the epoch's training episodes, the greedy evaluation, the totals.
  void FillRow(EpochRow& row, std::size_t epoch, std::int64_t t, const Evaluation& ev) const {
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
  void StartEpoch() {
    sum_ret = sum_cost = sum_vel = crashes = 0;
    finished = 0;
  }
  [[nodiscard]] std::vector<double> State() const {
    return {static_cast<double>(episodes), current.ret, current.cost, current.speed_sum,
            static_cast<double>(current.steps), static_cast<double>(crashes_total), cost_total};
  }
  /// Also reads the 3 values of PPO checkpoints written before the tally (episodes, crashes, cost: PPO's episodes
  /// never cross an epoch).
  void SetState(const std::vector<double>& v) {
    if (v.size() != 7 && v.size() != 3) throw InputError("corrupt checkpoint: episode counters");
    const bool old = v.size() == 3;
    episodes = CountFromState(v[0], "the episode count");
    current = old ? EpisodeStats{} : EpisodeStats{v[1], v[2], v[3], CountFromState(v[4], "the episode's steps")};
    crashes_total = CountFromState(v[old ? 1 : 5], "the crash count");
    cost_total = v[old ? 2 : 6];
  }
};

/// Greedy evaluation of `act` on `episodes` fixed episodes (seeds kEvalSeedBase + k).
inline Evaluation Evaluate(env::HighwayEnv& e, const std::function<int(const float*)>& act, int episodes) {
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

/// TrainConfig::record_every_epochs for a training loop: the first episode that starts in epochs 1, 1 + K, ... is
/// written to OUT/train_episodes/epoch_E.json with who drove each step; one still running at its epoch's end is
/// dropped (so a run resumed from an epoch-end checkpoint writes the same files). Epochs count from 0 here.
class TrainingRecorder {
 public:
  TrainingRecorder(std::string out, std::int64_t every) : out_(std::move(out)), every_(every) {}
  void EpisodeStart(const env::HighwayEnv& e, std::int64_t epoch) {
    if (every_ <= 0 || recorded_ || rec_ || epoch % every_ != 0) return;
    rec_ = std::make_unique<env::EpisodeRecorder>(e);
    rec_->Record(e, -1, nullptr);
  }
  void Step(const env::HighwayEnv& e, int action, const env::StepResult& r, bool teacher) {
    if (rec_) rec_->Record(e, action, &r, teacher ? "teacher" : "student");
  }
  void EpisodeEnd(std::int64_t epoch) {
    if (!rec_) return;
    WriteFileAtomic(out_ + "/train_episodes/epoch_" + std::to_string(epoch + 1) + ".json", rec_->Dump());
    rec_.reset();
    recorded_ = true;
  }
  void EpochEnd() {
    rec_.reset();
    recorded_ = false;
  }

 private:
  std::string out_;
  std::int64_t every_;
  std::unique_ptr<env::EpisodeRecorder> rec_;
  bool recorded_ = false;
};

inline torch::Tensor DoublesTensor(const std::vector<double>& v) {
  return torch::from_blob(const_cast<double*>(v.data()), {static_cast<std::int64_t>(v.size())}, torch::kFloat64)
      .clone();
}

inline std::vector<double> TensorDoubles(const torch::Tensor& t) {
  const torch::Tensor c = t.contiguous().to(torch::kFloat64);
  return {c.data_ptr<double>(), c.data_ptr<double>() + c.numel()};
}

/// A checkpoint's state vector, which must be finite (a NaN multiplier would surface later as a "diverged" run).
inline std::vector<double> FiniteDoubles(const torch::Tensor& t, const char* what) {
  std::vector<double> v = TensorDoubles(t);
  for (const double x : v) {
    if (!std::isfinite(x)) throw std::runtime_error(std::string("the ") + what + " holds NaN or infinite values");
  }
  return v;
}

inline torch::Tensor RngTensor(const Pcg64& rng) {
  std::vector<double> words;
  for (const std::uint64_t w : rng.GetState()) words.push_back(std::bit_cast<double>(w));
  return DoublesTensor(words);
}

inline void SetRng(Pcg64& rng, const torch::Tensor& t) {
  const std::vector<double> w = TensorDoubles(t);
  std::array<std::uint64_t, 6> words{};
  for (std::size_t k = 0; k < words.size(); ++k) words[k] = std::bit_cast<std::uint64_t>(w.at(k));
  rng.SetState(words);
}

/// "corrupt checkpoint 'PATH': WHY" in one line: LibTorch's errors carry a C++ backtrace that the user has no use for.
inline InputError CorruptCheckpoint(const std::string& path, const std::exception& e) {
  const auto* c10_error = dynamic_cast<const c10::Error*>(&e);
  return InputError("corrupt checkpoint '" + path +
                    "': " + (c10_error ? c10_error->what_without_backtrace() : e.what()));
}

/// A fresh tensor for every read: reading into a defined tensor would try to resize its storage.
inline torch::Tensor ReadTensor(torch::serialize::InputArchive& a, const std::string& key) {
  torch::Tensor value;
  a.read(key, value);
  return value;
}

/// Refuses (InputError) an archive whose records are not of the kinds this program writes, before LibTorch parses
/// it: its TorchScript code must be attribute declarations only, naming classes that exist, without cycles
/// (archive_check.cc: LibTorch 1.13's importer crashes on some other code).
void CheckArchiveRecords(const std::string& path);

/// Reads the LibTorch archive at PATH with `read`; whatever goes wrong but an InputError is one line, "corrupt
/// checkpoint 'PATH': WHY" (the checkpoint loaders of the trainers, teachers, eval and ft).
inline void ReadArchive(const std::string& path, const std::function<void(torch::serialize::InputArchive&)>& read) {
  try {
    CheckArchiveRecords(path);
    torch::serialize::InputArchive a;
    a.load_from(path);
    read(a);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw CorruptCheckpoint(path, e);
  }
}

/// WriteFileAtomic for a LibTorch writer: its errors are named without LibTorch's backtrace. (LibTorch 1.13's zip
/// writer, after a failed write, throws again from its destructor, std::terminate; WriteFileAtomic's stream never
/// fails, so a full disk is reported once the writer has finished.)
inline void WriteTorchFileAtomic(const std::string& path, const std::function<void(std::ostream&)>& write) {
  WriteFileAtomic(path, [&](std::ostream& out) {
    try {
      write(out);
    } catch (const c10::Error& e) {
      throw std::runtime_error(e.what_without_backtrace());
    }
  });
}

/// A checkpoint archive, written by WriteTorchFileAtomic.
inline void SaveArchiveAtomic(torch::serialize::OutputArchive& a, const std::string& path) {
  WriteTorchFileAtomic(path, [&](std::ostream& out) { a.save_to(out); });
}

/// RUN/actor.pt: the actor alone, under the key "actor" as in the checkpoint's learner archive. What eval, export,
/// bound and teachers load (a few hundred kB; the checkpoint holds the replay buffer too, up to 0.5 GB).
inline void SavePolicyFile(const torch::nn::Module& actor, const std::string& out) {
  torch::serialize::OutputArchive a, sub;
  actor.save(sub);
  a.write("actor", sub);
  SaveArchiveAtomic(a, out + "/actor.pt");
}

/// Stops a run before a non-finite number reaches its actions or its next epoch commit (the checkpoint of the
/// previous epoch stays): the first named value, then every parameter of `modules`, that is NaN or infinite is
/// named with the epoch (counted from 1) in a one-line DivergedError.
using NamedModules = std::vector<std::pair<std::string, torch::nn::Module*>>;
inline void RequireFinite(std::int64_t epoch, std::initializer_list<std::pair<const char*, double>> values,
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

/// The rows of a run directory's CSV files. The epoch commit is the checkpoint (written atomically, first, and
/// holding every metrics and episodes row); actor.pt (the actor alone), then metrics.csv, episodes.csv and
/// timing.csv are written after it and again on --resume, so a kill between two writes never leaves a run whose
/// metrics are ahead of its checkpoint or its actor file (`reproduce` counts a run as finished by its metrics).
/// Wall times are not state: timing.csv's rows are not in the checkpoint (which stays identical between identical
/// runs) but kept from the file across a resume; the epoch's row is written just before its commit, so that no kill
/// loses it (found by the kill test: a kill between the commit and the CSV writes dropped that epoch's row).
struct EpochTiming {
  double wall_s = 0, env_steps = 0, env_s = 0, grad_steps = 0, grad_s = 0;
};
struct RunRows {
  std::vector<EpochRow> epochs;
  std::string episodes_csv, timing_csv;

  /// The epoch's commit: `row` and its timing join the rows; the checkpoint (the trainer's state from `save`, then
  /// the rows) is written atomically; then the files derived from it.
  void CommitEpoch(const EpochRow& row, const EpochTiming& timing, const std::string& out,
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
  /// --resume: the trainer's state (`load`, which returns the step count it restored) and the rows from the
  /// checkpoint, then the files derived from them again (heals a kill between the commit and the CSV writes). A
  /// checkpoint is written at epoch ends only, so its step count is its last row's.
  /// A total step count other than the run's is its new plan: refused below the steps already trained (a run is
  /// not cut back), else recorded in train.json (total_steps and a plan_changes entry).
  void Resume(const std::string& out, const std::function<std::int64_t(torch::serialize::InputArchive&)>& load,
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
  static void RecordPlan(const std::string& out, std::int64_t trained, std::int64_t total_steps) {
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
  void WriteTiming(const std::string& out) const {
    WriteFileAtomic(out + "/timing.csv", std::string(kTimingHeader) + "\n" + timing_csv);
  }
  /// The files derived from the checkpoint (timing.csv apart: it is written before the commit).
  void Write(const std::string& out, const torch::nn::Module& actor) const {
    SavePolicyFile(actor, out);
    std::string csv = EpochCsvHeader();
    for (const EpochRow& r : epochs) csv += EpochCsvLine(r);
    WriteFileAtomic(out + "/metrics.csv", csv);
    WriteFileAtomic(out + "/episodes.csv",
                    "episode,env_steps,return,cost,crashed,steps,velocity,teacher_steps,first_teacher_step,"
                    "cost_teacher,takeovers\n" +
                        episodes_csv);
  }
  void Save(torch::serialize::OutputArchive& a) const {
    std::string csv;
    for (const EpochRow& r : epochs) csv += EpochCsvLine(r);
    a.write("rows", c10::IValue(csv));
    a.write("episodes_csv", c10::IValue(episodes_csv));
  }
  /// The checkpoint's rows, and timing.csv's rows of the epochs the checkpoint holds (a row that does not parse,
  /// or of a later epoch, is dropped: those epochs are trained again).
  void Load(torch::serialize::InputArchive& a, const std::string& out) {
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
  static constexpr const char* kTimingHeader = "epoch,wall_s,env_steps_per_s,grad_steps_per_s";
};

}  // namespace sratrl::rl
