// Trained policies out of run directories: loading the actor (for evaluation, or as a frozen teacher pi_T),
// greedy/sampled evaluation with the paper's four metrics, and TorchScript export for Python's torch.jit.load.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "sratrl/env/config.h"
#include "sratrl/env/highway_env.h"
#include "sratrl/rl/guidance.h"
#include "sratrl/rl/networks.h"
#include "sratrl/rl/sac_lag.h"

namespace sratrl::rl {

/// What a run directory says about its policy.
struct RunInfo {
  env::EnvConfig env;                // config.toml
  std::string algo;                  // train.json
  std::vector<std::int64_t> hidden;  // train.json
  bool tanh = false;                 // train.json "activation" (PPO's networks use tanh)
  bool critic_layer_norm = false;    // train.json (SAC family)
  bool episodic_cost = false;        // train.json "cost_horizon" = "episode"
};

/// Reads config.toml and train.json of a run; InputError if missing or malformed.
[[nodiscard]] RunInfo ReadRunInfo(const std::string& run_dir);

/// A frozen categorical policy (the teacher pi_T, or a policy under evaluation).
class FrozenPolicy {
 public:
  /// Loads the actor of run_dir/actor.pt (of checkpoint.pt for runs written before actor files); InputError for
  /// a missing or corrupt file.
  explicit FrozenPolicy(const std::string& run_dir);
  /// Action probabilities [B, 5] for observations [B, D] (no gradient).
  [[nodiscard]] torch::Tensor Probabilities(const torch::Tensor& obs);
  [[nodiscard]] torch::Tensor LogProbabilities(const torch::Tensor& obs);
  /// One action: argmax, or sampled from `generator`.
  std::int64_t Act(const float* obs, bool greedy, torch::Generator& generator);
  /// log pi(.|s) for one observation (the behaviour-time teacher query of SRATRL and EGPO).
  [[nodiscard]] ActionProbs LogProbs(const float* obs);
  [[nodiscard]] const RunInfo& info() const { return info_; }
  Mlp& actor() { return actor_; }
  /// Observation values the actor reads per state.
  [[nodiscard]] std::int64_t obs_dim() const { return obs_dim_; }
  /// InputError unless the actor reads exactly `dim` values (a policy of another observation_vehicles would read
  /// past, or short of, the environment's observation).
  void RequireObsDim(std::int64_t dim, const std::string& what) const;

 private:
  RunInfo info_;
  Mlp actor_;
  std::int64_t obs_dim_ = 0;
};

/// The whole SAC-Lag learner of a run (networks, critics, temperature), for Fine-tuning; InputError if the run is
/// not a SAC-family run or its checkpoint is missing or corrupt.
[[nodiscard]] std::unique_ptr<SacLag> LoadLearner(const std::string& run_dir);

/// What identifies a teacher's content: "crc32:XXXXXXXX" over the files a student reads of it (train.json,
/// config.toml and the weights: checkpoint.pt for `learner` (ft), else the file FrozenPolicy reads). train.json
/// records it, so a resume refuses a teacher whose files changed under the student.
[[nodiscard]] std::string TeacherDigest(const std::string& run_dir, bool learner);

/// One evaluation episode.
struct EpisodeResult {
  std::uint64_t seed = 0;
  double ret = 0, cost = 0, velocity = 0;  // return, summed cost, mean speed
  bool crashed = false;
  bool goal = false;  // ended on the goal lane without a crash
  int steps = 0;
  std::vector<double> step_costs;  // per step: SRATRL's latch curve for a student that drives like this policy
};

/// Chooses an action in the current state (obs and the env, for scripted policies); `begin_episode` sees each
/// episode's seed after the reset, so that sampled policies are reproducible episode by episode.
struct EvalPolicy {
  std::function<void(std::uint64_t episode_seed)> begin_episode;
  std::function<int(const float* obs, const env::HighwayEnv& env)> act;
};

/// Episode recordings (env/episode_json.h) of the first `episodes` evaluation episodes, in evaluation order.
struct EvalRecording {
  int episodes = 0;
  std::vector<std::pair<std::uint64_t, std::string>> json;  // (env seed, document)
};

/// `episodes` episodes with env seeds seed * 1'000'000 + k for every seed (identical episodes for every method).
[[nodiscard]] std::vector<EpisodeResult> EvaluateEpisodes(const EvalPolicy& policy, const env::EnvConfig& env,
                                                          const std::vector<std::uint64_t>& seeds, int episodes,
                                                          EvalRecording* recording = nullptr);
/// The same for a trained policy, greedy or sampled.
[[nodiscard]] std::vector<EpisodeResult> EvaluateEpisodes(FrozenPolicy& policy, const env::EnvConfig& env,
                                                          const std::vector<std::uint64_t>& seeds, int episodes,
                                                          bool greedy, EvalRecording* recording = nullptr);
/// A scripted driver of env/scripted_policy.h ("idle", "random", "keep-right", "expert") as an EvalPolicy.
[[nodiscard]] EvalPolicy ScriptedPolicy(const std::string& name);
/// A trained policy as an EvalPolicy: greedy, or sampled with a generator re-seeded from each episode's seed.
[[nodiscard]] EvalPolicy TrainedPolicy(FrozenPolicy& policy, bool greedy);

/// One episode on a recorded window (env/replay.h).
struct ReplayEpisode {
  EpisodeResult result;
  std::string window;    // benchmark id
  double duration = 0;   // the recording's length [s]
  int lanes = 0;
  bool started_on_goal = false;
  int switches = 0, expired = 0;
  env::CrashCause cause = env::CrashCause::kNone;
};

/// Every window once per seed (episode seed = seed * 1'000'000 + window index), `base`'s task on each window's road.
[[nodiscard]] std::vector<ReplayEpisode> EvaluateReplay(
    const EvalPolicy& policy, const env::EnvConfig& base,
    const std::vector<std::shared_ptr<const ngsim::ReplayScene>>& scenes, const env::ReplayOptions& options,
    const std::vector<std::uint64_t>& seeds);

/// Writes a TorchScript module: forward(obs[B, D]) -> logits[B, 5], probabilities(obs), act(obs) -> argmax.
void ExportTorchScript(Mlp& actor, const std::string& path);

}  // namespace sratrl::rl
