#include "sratrl/rl/policy_io.h"

#include <fmt/format.h>
#include <torch/script.h>
#include <zlib.h>

#include <filesystem>
#include <fstream>
#include <optional>
#include <nlohmann/json.hpp>

#include "sratrl/core/atomic_file.h"
#include "sratrl/core/methods.h"
#include "sratrl/core/check.h"
#include "sratrl/env/episode_json.h"
#include "sratrl/env/highway_env.h"
#include "sratrl/env/scripted_policy.h"
#include "sratrl/ngsim/replay_scene.h"
#include "checkpoint_io.h"

namespace sratrl::rl {

RunInfo ReadRunInfo(const std::string& run_dir) {
  RunInfo info;
  info.env = env::ParseEnvConfig(ReadFile(run_dir + "/config.toml"), run_dir + "/config.toml");
  try {
    const auto j = nlohmann::json::parse(ReadFile(run_dir + "/train.json"));
    info.algo = j.at("algo").get<std::string>();
    info.hidden = j.at("hidden").get<std::vector<std::int64_t>>();
    info.tanh = j.value("activation", std::string("relu")) == "tanh";
    info.critic_layer_norm = j.value("critic_layer_norm", false);  // runs before the option had none
    info.episodic_cost = j.value("cost_horizon", std::string("bootstrap")) == "episode";
  } catch (const nlohmann::json::exception& e) {
    throw InputError("malformed '" + run_dir + "/train.json': " + e.what());
  }
  return info;
}

namespace {

Mlp MakeActor(const RunInfo& info) {
  const env::HighwayEnv e(info.env);
  return Mlp(e.obs_size(), env::kNumActions, info.hidden, info.tanh);
}

}  // namespace

FrozenPolicy::FrozenPolicy(const std::string& run_dir) : info_(ReadRunInfo(run_dir)), actor_(MakeActor(info_)) {
  // The actor-only file; runs written before it have the actor in the checkpoint's learner archive only.
  const bool actor_file = std::filesystem::exists(run_dir + "/actor.pt");
  const std::string path = run_dir + (actor_file ? "/actor.pt" : "/checkpoint.pt");
  if (!std::filesystem::exists(path)) throw InputError("no checkpoint in '" + run_dir + "'");
  ReadArchive(path, [&](torch::serialize::InputArchive& archive) {
    torch::serialize::InputArchive learner, actor;
    if (actor_file) {
      archive.read("actor", actor);
    } else {
      archive.read("learner", learner);
      learner.read("actor", actor);
    }
    actor_->load(actor);
    RequireFiniteParameters(*actor_, "actor");
  });
  Freeze(*actor_);
  actor_->eval();
  obs_dim_ = actor_->parameters().front().size(1);
}

void FrozenPolicy::RequireObsDim(std::int64_t dim, const std::string& what) const {
  if (obs_dim_ != dim) {
    throw InputError(fmt::format("{} reads {} observation values per state, the environment gives {} (another "
                                 "observation_vehicles)", what, obs_dim_, dim));
  }
}

torch::Tensor FrozenPolicy::Probabilities(const torch::Tensor& obs) {
  torch::NoGradGuard no_grad;
  return EvaluatePolicy(actor_, obs).probs;
}

torch::Tensor FrozenPolicy::LogProbabilities(const torch::Tensor& obs) {
  torch::NoGradGuard no_grad;
  return EvaluatePolicy(actor_, obs).log_probs;
}

std::int64_t FrozenPolicy::Act(const float* obs, bool greedy, torch::Generator& generator) {
  torch::NoGradGuard no_grad;
  const auto dim = static_cast<std::int64_t>(actor_->parameters().front().size(1));
  const torch::Tensor x = torch::from_blob(const_cast<float*>(obs), {1, dim}, torch::kFloat32);
  const torch::Tensor logits = actor_->forward(x);
  if (greedy) return logits.argmax(-1).item<std::int64_t>();
  return torch::multinomial(torch::softmax(logits, -1), 1, false, generator).item<std::int64_t>();
}

ActionProbs FrozenPolicy::LogProbs(const float* obs) {
  torch::NoGradGuard no_grad;
  const auto dim = static_cast<std::int64_t>(actor_->parameters().front().size(1));
  const torch::Tensor x = torch::from_blob(const_cast<float*>(obs), {1, dim}, torch::kFloat32);
  const torch::Tensor lp = torch::log_softmax(actor_->forward(x), -1).contiguous();
  ActionProbs out{};
  const float* p = lp.data_ptr<float>();
  for (std::size_t a = 0; a < out.size(); ++a) out[a] = p[a];
  return out;
}

std::unique_ptr<SacLag> LoadLearner(const std::string& run_dir) {
  const RunInfo info = ReadRunInfo(run_dir);
  if (info.tanh) throw InputError("'" + run_dir + "' is a PPO run: Fine-tuning needs a SAC-family teacher");
  const std::string path = run_dir + "/checkpoint.pt";
  if (!std::filesystem::exists(path)) throw InputError("no checkpoint in '" + run_dir + "'");
  SacLagConfig c;
  c.obs_dim = env::HighwayEnv(info.env).obs_size();
  c.hidden = info.hidden;
  c.critic_layer_norm = info.critic_layer_norm;
  c.episodic_cost = info.episodic_cost;
  // Plain SAC trains no cost critic (its weights are the untrained ones).
  const MethodInfo* method = FindMethod(info.algo);
  c.use_cost = method == nullptr || method->uses_cost;
  auto learner = std::make_unique<SacLag>(c, 0);
  ReadArchive(path, [&](torch::serialize::InputArchive& archive) {
    torch::serialize::InputArchive sub;
    archive.read("learner", sub);
    learner->Load(sub);
  });
  return learner;
}

std::string TeacherDigest(const std::string& run_dir, bool learner) {
  const bool actor_file = !learner && std::filesystem::exists(run_dir + "/actor.pt");
  uLong crc = crc32(0L, Z_NULL, 0);
  for (const char* name : {"/train.json", "/config.toml", actor_file ? "/actor.pt" : "/checkpoint.pt"}) {
    std::ifstream in(run_dir + name, std::ios::binary);
    if (!in) throw InputError(fmt::format("cannot read the teacher's '{}{}'", run_dir, name));
    std::vector<char> chunk(1 << 20);
    while (in.read(chunk.data(), static_cast<std::streamsize>(chunk.size())) || in.gcount() > 0) {
      crc = crc32(crc, reinterpret_cast<const Bytef*>(chunk.data()), static_cast<uInt>(in.gcount()));
    }
  }
  return fmt::format("crc32:{:08x}", crc);
}

namespace {

// One episode from a reset with `seed`; recorded into `rec` when given.
EpisodeResult RunEpisode(const EvalPolicy& policy, env::HighwayEnv& e, std::uint64_t seed, std::vector<float>& obs,
                         std::optional<env::EpisodeRecorder>* rec) {
  EpisodeResult r;
  r.seed = seed;
  e.Reset(seed, obs.data());
  if (policy.begin_episode) policy.begin_episode(seed);
  if (rec != nullptr) {
    rec->emplace(e);
    (*rec)->Record(e, -1, nullptr);
  }
  env::StepResult s;
  double speed = 0;
  do {
    const int a = policy.act(obs.data(), e);
    s = e.Step(a, obs.data());
    if (rec != nullptr) (*rec)->Record(e, a, &s);
    r.ret += s.reward;
    r.cost += s.cost;
    r.step_costs.push_back(s.cost);
    speed += s.info.speed;
    ++r.steps;
  } while (!s.terminated && !s.truncated);
  r.crashed = s.info.crashed;
  r.goal = s.info.on_goal_lane && !s.info.crashed;
  r.velocity = speed / r.steps;
  return r;
}

}  // namespace

std::vector<EpisodeResult> EvaluateEpisodes(const EvalPolicy& policy, const env::EnvConfig& env_config,
                                            const std::vector<std::uint64_t>& seeds, int episodes,
                                            EvalRecording* recording) {
  env::HighwayEnv e(env_config);
  std::vector<float> obs(static_cast<std::size_t>(e.obs_size()));
  std::vector<EpisodeResult> out;
  for (const std::uint64_t seed : seeds) {
    for (int k = 0; k < episodes; ++k) {
      const std::uint64_t episode_seed = seed * 1000000ULL + static_cast<std::uint64_t>(k);
      std::optional<env::EpisodeRecorder> rec;
      const bool record = recording != nullptr && static_cast<int>(out.size()) < recording->episodes;
      out.push_back(RunEpisode(policy, e, episode_seed, obs, record ? &rec : nullptr));
      if (record) recording->json.emplace_back(episode_seed, rec->Dump());
    }
  }
  return out;
}

std::vector<EpisodeResult> EvaluateEpisodes(FrozenPolicy& policy, const env::EnvConfig& env_config,
                                            const std::vector<std::uint64_t>& seeds, int episodes, bool greedy,
                                            EvalRecording* recording) {
  return EvaluateEpisodes(TrainedPolicy(policy, greedy), env_config, seeds, episodes, recording);
}

EvalPolicy TrainedPolicy(FrozenPolicy& policy, bool greedy) {
  auto generator = std::make_shared<torch::Generator>(torch::make_generator<torch::CPUGeneratorImpl>(0));
  EvalPolicy p;
  p.begin_episode = [generator](std::uint64_t episode_seed) {
    *generator = torch::make_generator<torch::CPUGeneratorImpl>(DeriveSeed(episode_seed, 0xe7a1));
  };
  p.act = [&policy, generator, greedy](const float* obs, const env::HighwayEnv& e) {
    policy.RequireObsDim(e.obs_size(), "the policy");
    return static_cast<int>(policy.Act(obs, greedy, *generator));
  };
  return p;
}

std::vector<ReplayEpisode> EvaluateReplay(const EvalPolicy& policy, const env::EnvConfig& base,
                                          const std::vector<std::shared_ptr<const ngsim::ReplayScene>>& scenes,
                                          const env::ReplayOptions& options, const std::vector<std::uint64_t>& seeds) {
  std::vector<ReplayEpisode> out;
  for (const std::uint64_t seed : seeds) {
    for (std::size_t k = 0; k < scenes.size(); ++k) {
      env::HighwayEnv e(base, scenes[k], options);
      std::vector<float> obs(static_cast<std::size_t>(e.obs_size()));
      ReplayEpisode ep;
      ep.result = RunEpisode(policy, e, seed * 1000000ULL + k, obs, nullptr);
      ep.window = scenes[k]->name;
      ep.duration = scenes[k]->duration;
      ep.lanes = scenes[k]->lanes;
      ep.started_on_goal = scenes[k]->starts_on_goal();
      ep.switches = e.replay_stats().switches;
      ep.expired = e.replay_stats().expired;
      ep.cause = e.replay_stats().crash;
      out.push_back(std::move(ep));
    }
  }
  return out;
}

EvalPolicy ScriptedPolicy(const std::string& name) {
  std::shared_ptr<env::ScriptedPolicy> driver = env::MakeScriptedPolicy(name);
  EvalPolicy p;
  p.begin_episode = [driver](std::uint64_t episode_seed) { driver->BeginEpisode(episode_seed); };
  p.act = [driver](const float*, const env::HighwayEnv& e) { return driver->Act(e); };
  return p;
}

void ExportTorchScript(Mlp& actor, const std::string& path) {
  torch::jit::Module m("SratrlPolicy");
  std::vector<torch::Tensor> weights, biases;
  for (const auto& item : actor->named_parameters()) {
    (item.key().find("weight") != std::string::npos ? weights : biases).push_back(item.value().detach().clone());
  }
  // TorchScript source of the MLP (fmt, not string +: GCC 12 warns falsely on the concatenations).
  std::string body;
  for (std::size_t l = 0; l < weights.size(); ++l) {
    m.register_parameter(fmt::format("w{}", l), weights[l], false);
    m.register_parameter(fmt::format("b{}", l), biases[l], false);
    body += fmt::format("        x = torch.addmm(self.b{0}, x, self.w{0}.t())\n", l);
    if (l + 1 < weights.size()) body += actor->tanh() ? "        x = torch.tanh(x)\n" : "        x = torch.relu(x)\n";
  }
  m.define(fmt::format("def forward(self, obs):\n        x = obs\n{}        return x\n", body));
  m.define("def probabilities(self, obs):\n        return torch.softmax(self.forward(obs), -1)\n");
  m.define("def act(self, obs):\n        return torch.argmax(self.forward(obs), -1)\n");
  WriteTorchFileAtomic(path, [&](std::ostream& out) { m.save(out); });
}

}  // namespace sratrl::rl
