#include "sratrl/rl/replay_buffer.h"

#include <cmath>
#include <cstring>

namespace sratrl::rl {

ReplayBuffer::ReplayBuffer(std::int64_t capacity, std::int64_t obs_dim) : capacity_(capacity), obs_dim_(obs_dim) {
  TORCH_CHECK(capacity > 0 && obs_dim > 0, "ReplayBuffer: capacity and obs_dim must be positive");
  const auto f = torch::TensorOptions().dtype(torch::kFloat32);
  obs_ = torch::zeros({capacity, obs_dim}, f);
  next_obs_ = torch::zeros({capacity, obs_dim}, f);
  action_ = torch::zeros({capacity}, torch::TensorOptions().dtype(torch::kInt64));
  reward_ = torch::zeros({capacity}, f);
  cost_ = torch::zeros({capacity}, f);
  terminal_ = torch::zeros({capacity}, f);
  teacher_logp_ = torch::zeros({capacity}, f);
  proposal_ = torch::zeros({capacity}, torch::TensorOptions().dtype(torch::kInt64));
  flag_ = torch::zeros({capacity}, f);
  time_ = torch::zeros({capacity}, f);
}

void ReplayBuffer::Add(const Transition& t) {
  const std::int64_t i = next_;
  std::memcpy(obs_.data_ptr<float>() + i * obs_dim_, t.obs, sizeof(float) * static_cast<std::size_t>(obs_dim_));
  std::memcpy(next_obs_.data_ptr<float>() + i * obs_dim_, t.next_obs,
              sizeof(float) * static_cast<std::size_t>(obs_dim_));
  action_.data_ptr<std::int64_t>()[i] = t.action;
  reward_.data_ptr<float>()[i] = static_cast<float>(t.reward);
  cost_.data_ptr<float>()[i] = static_cast<float>(t.cost);
  terminal_.data_ptr<float>()[i] = t.terminal ? 1.0f : 0.0f;
  teacher_logp_.data_ptr<float>()[i] = static_cast<float>(t.teacher_logp);
  proposal_.data_ptr<std::int64_t>()[i] = t.proposal;
  flag_.data_ptr<float>()[i] = t.by_teacher ? 1.0f : 0.0f;
  time_.data_ptr<float>()[i] = static_cast<float>(t.time);
  next_ = (next_ + 1) % capacity_;
  size_ = std::min(size_ + 1, capacity_);
}

torch::Tensor ReplayBuffer::Indices(std::int64_t count, Pcg64& rng) const {
  TORCH_CHECK(size_ > 0, "ReplayBuffer: sampling from an empty buffer");
  torch::Tensor idx = torch::empty({count}, torch::TensorOptions().dtype(torch::kInt64));
  auto* p = idx.data_ptr<std::int64_t>();
  for (std::int64_t k = 0; k < count; ++k) p[k] = rng.Integers(size_);
  return idx;
}

Batch ReplayBuffer::Gather(const torch::Tensor& idx) const {
  Batch b;
  b.obs = obs_.index_select(0, idx);
  b.next_obs = next_obs_.index_select(0, idx);
  b.action = action_.index_select(0, idx);
  b.reward = reward_.index_select(0, idx);
  b.cost = cost_.index_select(0, idx);
  b.terminal = terminal_.index_select(0, idx);
  b.teacher_logp = teacher_logp_.index_select(0, idx);
  b.proposal = proposal_.index_select(0, idx);
  b.source = flag_.index_select(0, idx);
  b.time = time_.index_select(0, idx);
  return b;
}

Batch ReplayBuffer::Sample(std::int64_t batch, Pcg64& rng) const { return Gather(Indices(batch, rng)); }

Batch ReplayBuffer::SampleMixed(const ReplayBuffer& first, const ReplayBuffer& second, double share, std::int64_t batch,
                                Pcg64& rng) {
  std::int64_t n2 =
      second.size() == 0 ? 0 : static_cast<std::int64_t>(std::llround(share * static_cast<double>(batch)));
  if (first.size() == 0) n2 = batch;
  n2 = std::clamp<std::int64_t>(n2, 0, batch);
  const std::int64_t n1 = batch - n2;
  if (n2 == 0) return first.Sample(batch, rng);
  if (n1 == 0) return second.Sample(batch, rng);
  Batch a = first.Sample(n1, rng), c = second.Sample(n2, rng);
  Batch b;
  b.obs = torch::cat({a.obs, c.obs});
  b.next_obs = torch::cat({a.next_obs, c.next_obs});
  b.action = torch::cat({a.action, c.action});
  b.reward = torch::cat({a.reward, c.reward});
  b.cost = torch::cat({a.cost, c.cost});
  b.terminal = torch::cat({a.terminal, c.terminal});
  b.teacher_logp = torch::cat({a.teacher_logp, c.teacher_logp});
  b.proposal = torch::cat({a.proposal, c.proposal});
  b.source = torch::cat({a.source, c.source});
  b.time = torch::cat({a.time, c.time});
  return b;
}

std::vector<torch::Tensor> ReplayBuffer::State() const {
  std::vector<torch::Tensor> out;
  for (const torch::Tensor& t :
       {obs_, action_, reward_, cost_, next_obs_, terminal_, teacher_logp_, flag_, time_, proposal_}) {
    out.push_back(t.slice(0, 0, size_).clone());  // only the filled rows (a view would save its whole storage)
  }
  return out;
}

void ReplayBuffer::LoadState(const std::vector<torch::Tensor>& state, std::int64_t size, std::int64_t next) {
  TORCH_CHECK(state.size() >= 8 && state.size() <= 10 && size >= 0 && size <= capacity_ && next >= 0 &&
                  next < capacity_,
              "ReplayBuffer: corrupt state");
  std::vector<torch::Tensor> dst = {obs_,         action_, reward_, cost_,    next_obs_,
                                    terminal_,    teacher_logp_, flag_, time_, proposal_};
  dst.resize(state.size());
  time_.zero_();
  for (std::size_t k = 0; k < dst.size(); ++k) {
    TORCH_CHECK(state[k].size(0) == size && state[k].dtype() == dst[k].dtype(), "ReplayBuffer: corrupt state");
    dst[k].slice(0, 0, size).copy_(state[k]);
  }
  // Before the proposal column, column 6 held either method's value: SRATRL's log pi_T or EGPO-D's a_S (each
  // method reads its own column only).
  if (state.size() < 10) proposal_.slice(0, 0, size).copy_(state[6].to(torch::kInt64));
  size_ = size;
  next_ = next;
}

}  // namespace sratrl::rl
