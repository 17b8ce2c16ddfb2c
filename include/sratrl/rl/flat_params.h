// The parameters of one or more networks in one contiguous buffer, their gradients in another, and an Adam that
// steps the whole buffer at once. LibTorch's per-tensor Adam, gradient clipping and polyak update dispatch several
// operators per parameter tensor (about 300 per SAC-Lag step for 4 three-layer MLPs); on one flat buffer they are a
// handful, which is most of the gap between the step's time and its FLOP floor at H <= 256 (docs/learning.md).
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <vector>

namespace sratrl::rl {

class FlatParams {
 public:
  /// Moves every parameter of `modules` (in order) into one buffer: each parameter becomes a view of it, and
  /// (for trainable ones) its .grad a view of the gradient buffer, so autograd accumulates into that buffer.
  explicit FlatParams(const std::vector<torch::nn::Module*>& modules);

  [[nodiscard]] torch::Tensor& data() { return data_; }
  [[nodiscard]] const torch::Tensor& data() const { return data_; }
  [[nodiscard]] torch::Tensor& grad() { return grad_; }
  /// The part of the buffers holding module k's parameters.
  [[nodiscard]] torch::Tensor DataOf(std::size_t k) const;
  [[nodiscard]] torch::Tensor GradOf(std::size_t k) const;

  void ZeroGrad() { grad_.zero_(); }
  /// torch::nn::utils::clip_grad_norm_ on module k's gradient: scale by min(1, max_norm / (|g| + 1e-6)).
  /// fused: one loop over the buffer (the native engine's), equal to LibTorch's operators to rounding.
  void ClipGradNorm(std::size_t k, double max_norm, bool fused = false);

 private:
  torch::Tensor data_, grad_;
  std::vector<std::int64_t> offsets_;  // start of module k; offsets_.back() = total size
};

/// to <- (1 - tau) to + tau from over whole buffers (same architectures in the same order); fused as above.
void PolyakUpdate(FlatParams& to, const FlatParams& from, double tau, bool fused = false);

/// Adam exactly as LibTorch's torch::optim::Adam (no weight decay, no amsgrad), on one flat buffer.
class FlatAdam {
 public:
  FlatAdam(FlatParams& params, double lr, double eps, double beta1 = 0.9, double beta2 = 0.999);
  /// fused = false: LibTorch's operator sequence (bit for bit its Adam); true: the same arithmetic in one loop over
  /// the buffers (the native engine's; equal to rounding), on the same state.
  void Step(bool fused = false);

  void Save(torch::serialize::OutputArchive& archive, const std::string& prefix) const;
  /// Reads what Save wrote; a checkpoint from before flat parameters holds a torch::optim::Adam archive named
  /// `legacy_name` over `legacy_params` instead, and is converted.
  void Load(torch::serialize::InputArchive& archive, const std::string& prefix, const std::string& legacy_name,
            const std::vector<torch::Tensor>& legacy_params);

 private:
  FlatParams& params_;
  double lr_, eps_, beta1_, beta2_;
  std::int64_t step_ = 0;
  torch::Tensor exp_avg_, exp_avg_sq_;
};

}  // namespace sratrl::rl
