// N environments stepped together on worker threads, with automatic reset. Env i is first reset with seed
// base_seed + i (EnvPool's convention); later resets continue its own generator, so results do not depend on the
// number of threads.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "sratrl/env/highway_env.h"

namespace sratrl::env {

/// Output of one batched step; arrays are indexed by env.
struct BatchStep {
  std::vector<float> obs;        // N * obs_size: next observation (the reset one where an episode ended)
  std::vector<float> final_obs;  // N * obs_size: the episode's last observation where done, else a copy of obs
  std::vector<double> reward, cost;
  std::vector<std::uint8_t> terminated, truncated;
  std::vector<StepInfo> info;
};

class BatchedEnv {
 public:
  BatchedEnv(const EnvConfig& config, int num_envs, std::uint64_t base_seed, int threads);
  ~BatchedEnv();
  BatchedEnv(const BatchedEnv&) = delete;
  BatchedEnv& operator=(const BatchedEnv&) = delete;

  /// Resets every env (with its seed on the first call); returns N * obs_size observations.
  const std::vector<float>& Reset();
  /// Steps env i with actions[i]; ended episodes are reset in the same call.
  const BatchStep& Step(std::span<const int> actions);
  /// The next Reset seeds env i with base_seed + i again (as on the first call).
  void Reseed(std::uint64_t base_seed);
  /// The next Reset seeds env i with seeds[i]; nullopt leaves env i's generator as it is (Gymnasium's
  /// reset(seed=[...]), None entries included). One seed per env.
  void ReseedEach(std::span<const std::optional<std::uint64_t>> seeds);
  /// The buffers Reset (obs, info) and Step (all) write into; their addresses never change.
  [[nodiscard]] const BatchStep& last() const { return out_; }

  [[nodiscard]] int size() const { return static_cast<int>(envs_.size()); }
  [[nodiscard]] int obs_size() const { return envs_.front()->obs_size(); }
  [[nodiscard]] const HighwayEnv& env(int i) const { return *envs_[static_cast<std::size_t>(i)]; }

 private:
  void ForEachEnv(const std::function<void(std::size_t)>& fn);

  std::vector<std::unique_ptr<HighwayEnv>> envs_;
  std::vector<std::optional<std::uint64_t>> next_seed_;  // the seed of env i's next Reset, if any
  bool reset_once_ = false;
  struct Pool;  // the TBB arena, kept out of this header
  std::unique_ptr<Pool> pool_;
  BatchStep out_;
};

}  // namespace sratrl::env
