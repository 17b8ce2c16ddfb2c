#include "sratrl/env/batched_env.h"

#include <tbb/task_arena.h>

#include <algorithm>
#include <utility>

#include "sratrl/core/check.h"
#include "sratrl/env/parallel_chunks.h"

namespace sratrl::env {

struct BatchedEnv::Pool {
  explicit Pool(int threads) : arena(threads) {}
  tbb::task_arena arena;
};

BatchedEnv::BatchedEnv(const EnvConfig& config, int num_envs, std::uint64_t base_seed, int threads)
    : pool_(std::make_unique<Pool>(std::max(1, threads))) {
  for (int i = 0; i < std::max(1, num_envs); ++i) envs_.push_back(std::make_unique<HighwayEnv>(config, base_seed + i));
  next_seed_.resize(envs_.size());
  Reseed(base_seed);
  const std::size_t n = envs_.size(), d = static_cast<std::size_t>(obs_size());
  out_.obs.assign(n * d, 0.0f);
  out_.final_obs.assign(n * d, 0.0f);
  out_.reward.assign(n, 0.0);
  out_.cost.assign(n, 0.0);
  out_.terminated.assign(n, 0);
  out_.truncated.assign(n, 0);
  out_.info.assign(n, StepInfo{});
}

BatchedEnv::~BatchedEnv() = default;

void BatchedEnv::ForEachEnv(const std::function<void(std::size_t)>& fn) {
  // Static partitioning: each worker always gets the same envs; the results do not depend on it anyway.
  pool_->arena.execute([&] {
    ParallelChunks(
        envs_.size(), [&](std::size_t begin, std::size_t end) {
          for (std::size_t i = begin; i < end; ++i) fn(i);
        },
        Partition::kStatic);
  });
}

const std::vector<float>& BatchedEnv::Reset() {
  const auto d = static_cast<std::size_t>(obs_size());
  ForEachEnv([&](std::size_t i) {
    out_.info[i] = envs_[i]->Reset(std::exchange(next_seed_[i], std::nullopt), out_.obs.data() + i * d);
  });
  reset_once_ = true;
  return out_.obs;
}

void BatchedEnv::Reseed(std::uint64_t base_seed) {
  for (std::size_t i = 0; i < next_seed_.size(); ++i) next_seed_[i] = base_seed + i;
}

void BatchedEnv::ReseedEach(std::span<const std::optional<std::uint64_t>> seeds) {
  SRATRL_CHECK(seeds.size() == next_seed_.size(), "one seed per env");
  std::copy(seeds.begin(), seeds.end(), next_seed_.begin());
}

const BatchStep& BatchedEnv::Step(std::span<const int> actions) {
  SRATRL_CHECK(reset_once_, "BatchedEnv::Step called before Reset");
  SRATRL_CHECK(actions.size() == envs_.size(), "one action per env");
  const auto d = static_cast<std::size_t>(obs_size());
  ForEachEnv([&](std::size_t i) {
    float* obs = out_.obs.data() + i * d;
    const StepResult s = envs_[i]->Step(actions[i], obs);
    out_.reward[i] = s.reward;
    out_.cost[i] = s.cost;
    out_.terminated[i] = s.terminated;
    out_.truncated[i] = s.truncated;
    out_.info[i] = s.info;
    std::copy(obs, obs + d, out_.final_obs.data() + i * d);
    if (s.terminated || s.truncated) envs_[i]->Reset(std::nullopt, obs);
  });
  return out_;
}

}  // namespace sratrl::env
