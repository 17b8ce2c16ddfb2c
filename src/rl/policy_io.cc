#include "sratrl/rl/policy_io.h"

#include <fmt/format.h>
#include <torch/script.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "sratrl/core/atomic_file.h"
#include "sratrl/core/check.h"
#include "sratrl/env/highway_env.h"

namespace sratrl::rl {

RunInfo ReadRunInfo(const std::string& run_dir) {
  RunInfo info;
  info.env = env::ParseEnvConfig(ReadFile(run_dir + "/config.toml"), run_dir + "/config.toml");
  try {
    const auto j = nlohmann::json::parse(ReadFile(run_dir + "/train.json"));
    info.algo = j.at("algo").get<std::string>();
    info.hidden = j.at("hidden").get<std::vector<std::int64_t>>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError("malformed '" + run_dir + "/train.json': " + e.what());
  }
  return info;
}

namespace {

Mlp MakeActor(const RunInfo& info) {
  const env::HighwayEnv e(info.env);
  return Mlp(e.obs_size(), env::kNumActions, info.hidden);
}

}  // namespace

FrozenPolicy::FrozenPolicy(const std::string& run_dir) : info_(ReadRunInfo(run_dir)), actor_(MakeActor(info_)) {
  const std::string path = run_dir + "/checkpoint.pt";
  if (!std::filesystem::exists(path)) throw InputError("no checkpoint in '" + run_dir + "'");
  try {
    torch::serialize::InputArchive archive, learner, actor;
    archive.load_from(path);
    archive.read("learner", learner);
    learner.read("actor", actor);
    actor_->load(actor);
  } catch (const std::exception& e) {
    throw InputError("corrupt checkpoint '" + path + "': " + e.what());
  }
  Freeze(*actor_);
  actor_->eval();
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

std::vector<EpisodeResult> EvaluateEpisodes(FrozenPolicy& policy, const env::EnvConfig& env_config,
                                            const std::vector<std::uint64_t>& seeds, int episodes, bool greedy) {
  env::HighwayEnv e(env_config);
  std::vector<float> obs(static_cast<std::size_t>(e.obs_size()));
  std::vector<EpisodeResult> out;
  for (const std::uint64_t seed : seeds) {
    torch::Generator generator = torch::make_generator<torch::CPUGeneratorImpl>(DeriveSeed(seed, 0xe7a1));
    for (int k = 0; k < episodes; ++k) {
      EpisodeResult r;
      r.seed = seed * 1000000ULL + static_cast<std::uint64_t>(k);
      e.Reset(r.seed, obs.data());
      env::StepResult s;
      double speed = 0;
      do {
        s = e.Step(static_cast<int>(policy.Act(obs.data(), greedy, generator)), obs.data());
        r.ret += s.reward;
        r.cost += s.cost;
        speed += s.info.speed;
        ++r.steps;
      } while (!s.terminated && !s.truncated);
      r.crashed = s.info.crashed;
      r.velocity = speed / r.steps;
      out.push_back(r);
    }
  }
  return out;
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
    if (l + 1 < weights.size()) body += "        x = torch.relu(x)\n";
  }
  m.define(fmt::format("def forward(self, obs):\n        x = obs\n{}        return x\n", body));
  m.define("def probabilities(self, obs):\n        return torch.softmax(self.forward(obs), -1)\n");
  m.define("def act(self, obs):\n        return torch.argmax(self.forward(obs), -1)\n");
  const std::string tmp = path + ".tmp";
  m.save(tmp);
  std::filesystem::rename(tmp, path);
}

}  // namespace sratrl::rl
