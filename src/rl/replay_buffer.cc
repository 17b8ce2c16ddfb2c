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
  extra_ = torch::zeros({capacity}, f);
  flag_ = torch::zeros({capacity}, f);
  time_ = torch::zeros({capacity}, f);
}

void ReplayBuffer::Add(const float* obs, std::int64_t action, double reward, double cost, const float* next_obs,
                       bool terminal, double extra, bool flag, double time) {
  const std::int64_t i = next_;
  std::memcpy(obs_.data_ptr<float>() + i * obs_dim_, obs, sizeof(float) * static_cast<std::size_t>(obs_dim_));
  std::memcpy(next_obs_.data_ptr<float>() + i * obs_dim_, next_obs, sizeof(float) * static_cast<std::size_t>(obs_dim_));
  action_.data_ptr<std::int64_t>()[i] = action;
  reward_.data_ptr<float>()[i] = static_cast<float>(reward);
  cost_.data_ptr<float>()[i] = static_cast<float>(cost);
  terminal_.data_ptr<float>()[i] = terminal ? 1.0f : 0.0f;
  extra_.data_ptr<float>()[i] = static_cast<float>(extra);
  flag_.data_ptr<float>()[i] = flag ? 1.0f : 0.0f;
  time_.data_ptr<float>()[i] = static_cast<float>(time);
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
  b.extra = extra_.index_select(0, idx);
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
  b.extra = torch::cat({a.extra, c.extra});
  b.source = torch::cat({a.source, c.source});
  b.time = torch::cat({a.time, c.time});
  return b;
}

std::vector<torch::Tensor> ReplayBuffer::State() const {
  std::vector<torch::Tensor> out;
  for (const torch::Tensor& t : {obs_, action_, reward_, cost_, next_obs_, terminal_, extra_, flag_, time_}) {
    out.push_back(t.slice(0, 0, size_).clone());  // only the filled rows (a view would save its whole storage)
  }
  return out;
}

void ReplayBuffer::LoadState(const std::vector<torch::Tensor>& state, std::int64_t size, std::int64_t next) {
  TORCH_CHECK((state.size() == 8 || state.size() == 9) && size >= 0 && size <= capacity_ && next >= 0 &&
                  next < capacity_,
              "ReplayBuffer: corrupt state");
  std::vector<torch::Tensor> dst = {obs_, action_, reward_, cost_, next_obs_, terminal_, extra_, flag_, time_};
  dst.resize(state.size());
  time_.zero_();
  for (std::size_t k = 0; k < dst.size(); ++k) {
    TORCH_CHECK(state[k].size(0) == size && state[k].dtype() == dst[k].dtype(), "ReplayBuffer: corrupt state");
    dst[k].slice(0, 0, size).copy_(state[k]);
  }
  size_ = size;
  next_ = next;
}

}  // namespace sratrl::rl
