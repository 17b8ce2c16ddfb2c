// Networks of the discrete SAC family (algorithms-spec §0.3): MLPs with ReLU, one output per action (PPO: tanh).
//
//   s [B, D] -> Linear(D, h1) [-> LayerNorm(h1)] -> ReLU -> ... -> Linear(h_k, 5) -> [B, 5]
//
// The optional LayerNorm after each hidden Linear (the critics' default, docs/learning.md "divergence") bounds the
// features the output layer sees, which keeps the bootstrapped critics from running away (Ball et al. 2023).
// The actor's outputs are logits (log_softmax gives log pi); each critic outputs Q(s, a) for all 5 actions.
// Only rl/ and the training apps include this header (it pulls in LibTorch).
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <vector>

namespace sratrl::rl {

/// Multi-layer perceptron with ReLU (SAC family) or tanh (PPO, spec §3.2) between layers and a linear output;
/// layer_norm puts a LayerNorm (with its affine weight and bias) after each hidden Linear.
class MlpImpl : public torch::nn::Module {
 public:
  MlpImpl(std::int64_t in, std::int64_t out, const std::vector<std::int64_t>& hidden, bool tanh = false,
          bool layer_norm = false);
  torch::Tensor forward(const torch::Tensor& x);
  [[nodiscard]] bool tanh() const { return tanh_; }

 private:
  bool tanh_;
  torch::nn::Sequential net_;
};
TORCH_MODULE(Mlp);

/// A categorical policy evaluated on a batch.
struct PolicyOutput {
  torch::Tensor logits;     // [B, A]
  torch::Tensor log_probs;  // [B, A], log_softmax(logits)
  torch::Tensor probs;      // [B, A], exp(log_probs)
};

/// log_softmax then exp (never the log of a softmax; spec §0.5 rule 2).
[[nodiscard]] PolicyOutput EvaluatePolicy(Mlp& actor, const torch::Tensor& obs);

/// Copies `from`'s parameters into `to` (same architecture).
void HardCopy(torch::nn::Module& to, const torch::nn::Module& from);

/// Module::load, but copying into the existing parameter tensors (Module::load replaces their storage, which would
/// cut them loose from a FlatParams buffer); a shape mismatch is an error naming the parameter.
void LoadInPlace(torch::nn::Module& m, torch::serialize::InputArchive& archive);

/// Sets requires_grad(false) on every parameter (target networks, frozen teachers).
void Freeze(torch::nn::Module& m);

}  // namespace sratrl::rl
