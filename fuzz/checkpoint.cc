// The checkpoint loaders (LibTorch archives): a SAC-Lag and a PPO-Lag run of a few steps are trained once per
// process into a temporary folder; each input then replaces one file of one run, chosen by its first byte (% 4):
//   0 actor.pt of the SAC run   -> FrozenPolicy (what eval, export, bound and teachers load), then one action
//   1 checkpoint.pt of the SAC run, without actor.pt -> FrozenPolicy from the checkpoint, and LoadLearner (ft)
//   2 checkpoint.pt of the SAC run  -> OffPolicyTrainer::Run(resume) (the run is finished: nothing is trained)
//   3 checkpoint.pt of the PPO run  -> PpoTrainer::Run(resume), and FrozenPolicy (a PPO actor, tanh)
// Bit 2 of the first byte picks the encoding of the rest: the file's bytes, or the records of its zip archive
// (u16 name length, name, u32 data length, data; written as a valid archive by LibTorch's own writer) — the zip
// reader checks each record's CRC, so only the second form lets mutations reach the pickles, the TorchScript code
// and the tensor data behind it. SRATRL_FUZZ_SEEDS=DIR writes the real files in both forms as seeds and exits.
#include <caffe2/serialize/inline_container.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <sstream>
#include <unordered_set>

#include "harness.h"
#include "sratrl/core/atomic_file.h"
#include "sratrl/env/registry.h"
#include "sratrl/rl/policy_io.h"
#include "sratrl/rl/ppo_lag.h"
#include "sratrl/rl/trainer.h"

namespace {

namespace fs = std::filesystem;
using sratrl::env::EnvConfig;
using sratrl::rl::TrainConfig;

constexpr std::int64_t kSteps = 40;

EnvConfig TinyEnv() {
  EnvConfig e = sratrl::env::ScenarioDefaults("lanechange");
  e.duration = 6;
  return e;
}

TrainConfig TinyTraining(const std::string& algo) {
  TrainConfig c;
  c.method = sratrl::MethodNamed(algo).id;
  c.total_steps = kSteps;
  c.epoch_steps = 20;
  c.update_every = 10;
  c.updates_per_phase = 2;
  c.update_after = 10;
  c.batch = 8;
  c.eval_episodes = 1;
  c.buffer_capacity = 64;
  c.seed = 1;
  c.sac.hidden = {8};
  return c;
}

sratrl::rl::PpoLagConfig TinyPpo() {
  sratrl::rl::PpoLagConfig p;
  p.hidden = {8};
  p.minibatch = 10;
  p.update_iters = 1;
  return p;
}

struct Runs {
  fs::path root, sac, ppo;
  std::string sac_checkpoint, sac_actor, ppo_checkpoint, ppo_actor;
};

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

const Runs& TheRuns() {
  static const Runs runs = [] {
    Runs r;
    r.root = fs::temp_directory_path() / ("sratrl_fuzz_checkpoint_" + std::to_string(::getpid()));
    r.sac = r.root / "sac";
    r.ppo = r.root / "ppo";
    sratrl::rl::OffPolicyTrainer(TinyEnv(), TinyTraining("sac-lag"), r.sac.string()).Run(false);
    sratrl::rl::PpoTrainer(TinyEnv(), TinyTraining("ppo-lag"), TinyPpo(), r.ppo.string()).Run(false);
    r.sac_checkpoint = Slurp(r.sac / "checkpoint.pt");
    r.sac_actor = Slurp(r.sac / "actor.pt");
    r.ppo_checkpoint = Slurp(r.ppo / "checkpoint.pt");
    r.ppo_actor = Slurp(r.ppo / "actor.pt");
    std::atexit([] {
      std::error_code ec;
      fs::remove_all(fs::temp_directory_path() / ("sratrl_fuzz_checkpoint_" + std::to_string(::getpid())), ec);
    });
    return r;
  }();
  return runs;
}

// A zip archive as records (the harness's second encoding), and back. Records LibTorch's writer refuses (a name
// twice, the version it writes itself) make the input unusable: nullopt.
std::string ToRecords(const std::string& zip) {
  std::istringstream in(zip);
  caffe2::serialize::PyTorchStreamReader reader(std::make_unique<caffe2::serialize::IStreamAdapter>(&in));
  std::string out;
  for (const std::string& name : reader.getAllRecords()) {
    auto [data, size] = reader.getRecord(name);
    const auto n = static_cast<std::uint16_t>(name.size());
    const auto m = static_cast<std::uint32_t>(size);
    out.append(reinterpret_cast<const char*>(&n), 2).append(name);
    out.append(reinterpret_cast<const char*>(&m), 4).append(static_cast<const char*>(data.get()), size);
  }
  return out;
}

std::optional<std::string> FromRecords(const std::string& records) {
  std::string zip;
  try {
    caffe2::serialize::PyTorchStreamWriter writer([&](const void* p, std::size_t n) {
      zip.append(static_cast<const char*>(p), n);
      return n;
    });
    std::unordered_set<std::string> names;
    std::size_t at = 0;
    while (at + 2 <= records.size()) {
      std::uint16_t n = 0;
      std::memcpy(&n, records.data() + at, 2);
      at += 2;
      const std::string name = records.substr(at, n);
      at = std::min(at + n, records.size());
      std::uint32_t m = 0;
      if (at + 4 <= records.size()) std::memcpy(&m, records.data() + at, 4);
      at = std::min(at + 4, records.size());
      const std::string data = records.substr(at, m);
      at = std::min(at + static_cast<std::size_t>(m), records.size());
      if (name.empty() || name == "version" || !names.insert(name).second) continue;
      writer.writeRecord(name, data.data(), data.size());
    }
    writer.writeEndOfFile();
  } catch (const std::exception&) {
    return std::nullopt;
  }
  return zip;
}

void Put(const fs::path& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }

// A resumed run that trains the steps a corrupt checkpoint left may stop with DivergedError (exit 4, one line).
template <typename Fn>
void ExpectResumedOrRefused(Fn&& resume) {
  sratrl::fuzz::ExpectParsedOrInputError([&] {
    try {
      resume();
    } catch (const sratrl::DivergedError&) {
    }
  });
}

void Act(sratrl::rl::FrozenPolicy& policy) {
  std::vector<float> obs(static_cast<std::size_t>(sratrl::env::HighwayEnv(TinyEnv()).obs_size()), 0.0F);
  policy.RequireObsDim(static_cast<std::int64_t>(obs.size()), "the policy");
  (void)policy.LogProbs(obs.data());
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const Runs& r = TheRuns();
  if (const char* dir = std::getenv("SRATRL_FUZZ_SEEDS")) {
    fs::create_directories(dir);
    const char* names[] = {"sac_actor", "sac_checkpoint_policy", "sac_checkpoint_resume", "ppo_checkpoint_resume"};
    const std::string* files[] = {&r.sac_actor, &r.sac_checkpoint, &r.sac_checkpoint, &r.ppo_checkpoint};
    for (std::size_t k = 0; k < 4; ++k) {
      const std::string name = names[k];
      Put(fs::path(dir) / name, std::string(1, static_cast<char>(k)) + *files[k]);
      const std::string records = ToRecords(*files[k]);
      Put(fs::path(dir) / (name + "_records"), std::string(1, static_cast<char>(k | 4)) + records);
      // The records form must give back a loadable archive, or its mutations would test nothing.
      std::istringstream zip(FromRecords(records).value());
      torch::serialize::InputArchive archive;
      archive.load_from(zip);
    }
    std::exit(0);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const Runs& r = TheRuns();
  std::string bytes = sratrl::fuzz::Text(data + 1, size - 1);
  if ((data[0] & 4) != 0) {
    std::optional<std::string> zip = FromRecords(bytes);
    if (!zip) return 0;
    bytes = std::move(*zip);
  }
  switch (data[0] % 4) {
    case 0:
      Put(r.sac / "actor.pt", bytes);
      sratrl::fuzz::ExpectParsedOrInputError([&] {
        sratrl::rl::FrozenPolicy p(r.sac.string());
        Act(p);
      });
      Put(r.sac / "actor.pt", r.sac_actor);
      break;
    case 1:
      fs::remove(r.sac / "actor.pt");
      Put(r.sac / "checkpoint.pt", bytes);
      sratrl::fuzz::ExpectParsedOrInputError([&] {
        sratrl::rl::FrozenPolicy p(r.sac.string());
        Act(p);
      });
      sratrl::fuzz::ExpectParsedOrInputError([&] { (void)sratrl::rl::LoadLearner(r.sac.string()); });
      Put(r.sac / "checkpoint.pt", r.sac_checkpoint);
      Put(r.sac / "actor.pt", r.sac_actor);
      break;
    case 2:
      Put(r.sac / "checkpoint.pt", bytes);
      ExpectResumedOrRefused(
          [&] { sratrl::rl::OffPolicyTrainer(TinyEnv(), TinyTraining("sac-lag"), r.sac.string()).Run(true); });
      Put(r.sac / "checkpoint.pt", r.sac_checkpoint);
      Put(r.sac / "actor.pt", r.sac_actor);
      break;
    default:
      Put(r.ppo / "checkpoint.pt", bytes);
      ExpectResumedOrRefused(
          [&] { sratrl::rl::PpoTrainer(TinyEnv(), TinyTraining("ppo-lag"), TinyPpo(), r.ppo.string()).Run(true); });
      sratrl::fuzz::ExpectParsedOrInputError([&] {
        fs::remove(r.ppo / "actor.pt");
        sratrl::rl::FrozenPolicy p(r.ppo.string());
        Act(p);
      });
      Put(r.ppo / "checkpoint.pt", r.ppo_checkpoint);
      Put(r.ppo / "actor.pt", r.ppo_actor);
      break;
  }
  return 0;
}
