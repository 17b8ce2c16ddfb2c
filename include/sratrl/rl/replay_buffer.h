// Replay buffer in preallocated tensors (no per-sample allocation), uniform sampling with replacement from the
// buffer's own seeded generator, and mixed sampling from two buffers (SRATRL's dual-source replay).
#pragma once

#include <torch/torch.h>

#include <cstdint>

#include "sratrl/core/rng.h"

namespace sratrl::rl {

/// A minibatch; per-sample scalars are [B] tensors (spec §0.5 rule 1).
struct Batch {
  torch::Tensor obs;       // [B, D] float
  torch::Tensor action;    // [B] long
  torch::Tensor reward;    // [B] float
  torch::Tensor cost;      // [B] float
  torch::Tensor next_obs;  // [B, D] float
  torch::Tensor terminal;  // [B] float, 1 where the episode terminated (not truncated)
  torch::Tensor teacher_logp;  // [B] float, SRATRL: log pi_T(a|s) of the stored action (0 for the others)
  torch::Tensor proposal;      // [B] long, EGPO-D: the student's proposed action a_S (0 for the others)
  torch::Tensor source;    // [B] float, the stored flag: 1 for teacher-executed rows (SRATRL's D^T, EGPO takeovers)
  torch::Tensor time;      // [B] float, t / T of the state s in its episode (0 at the first step)
};

/// One stored transition; `time` is t / T of obs in its episode.
struct Transition {
  const float* obs = nullptr;
  std::int64_t action = 0;
  double reward = 0, cost = 0;
  const float* next_obs = nullptr;
  bool terminal = false;
  bool by_teacher = false;  // stored as Batch::source
  double time = 0;
  double teacher_logp = 0;    // SRATRL
  std::int64_t proposal = 0;  // EGPO-D
};

class ReplayBuffer {
 public:
  ReplayBuffer(std::int64_t capacity, std::int64_t obs_dim);

  /// Stores one transition (overwrites the oldest once full).
  void Add(const Transition& t);
  [[nodiscard]] std::int64_t size() const { return size_; }
  [[nodiscard]] std::int64_t capacity() const { return capacity_; }

  /// `batch` transitions uniformly with replacement.
  [[nodiscard]] Batch Sample(std::int64_t batch, Pcg64& rng) const;
  /// round(share * batch) from `second`, the rest from `first` (an empty buffer contributes nothing); rows keep
  /// their stored flags as `source`.
  [[nodiscard]] static Batch SampleMixed(const ReplayBuffer& first, const ReplayBuffer& second, double share,
                                         std::int64_t batch, Pcg64& rng);

  /// The filled rows of every stored tensor (for checkpoints); LoadState also takes the 8 and 9 tensors of
  /// checkpoints written before the time column (their times read as 0) and the proposal column.
  [[nodiscard]] std::vector<torch::Tensor> State() const;
  void LoadState(const std::vector<torch::Tensor>& state, std::int64_t size, std::int64_t next);
  [[nodiscard]] std::int64_t next() const { return next_; }

 private:
  [[nodiscard]] torch::Tensor Indices(std::int64_t count, Pcg64& rng) const;
  [[nodiscard]] Batch Gather(const torch::Tensor& idx) const;

  std::int64_t capacity_, obs_dim_;
  std::int64_t size_ = 0, next_ = 0;
  torch::Tensor obs_, action_, reward_, cost_, next_obs_, terminal_, teacher_logp_, flag_, time_, proposal_;
};

}  // namespace sratrl::rl
