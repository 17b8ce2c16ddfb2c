// Networks of the discrete SAC family (algorithms-spec §0.3): MLPs with ReLU, one output per action (PPO: tanh).
//
//   s [B, D] -> Linear(D, h1) [-> LayerNorm(h1)] -> ReLU -> ... -> Linear(h_k, 5) -> [B, 5]
//
// The optional LayerNorm after each hidden Linear (the critics' default, docs/results/HISTORY.md "Divergence") bounds the
// features the output layer sees, which keeps the bootstrapped critics from running away (Ball et al. 2023).
// The actor's outputs are logits (log_softmax gives log pi); each critic outputs Q(s, a) for all 5 actions.
// Only rl/ and the training apps include this header (it pulls in LibTorch).
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <string>
#include <vector>

namespace sratrl::rl {

/// The arithmetic of an MLP's matrix products. kBf16: the hidden-to-hidden Linears (all but the first and the
/// last, which hold almost all of the FLOPs at width 256) multiply in bfloat16 (oneDNN's AVX512-BF16 kernels, fp32
/// accumulation) from fp32 master weights, and their outputs return to fp32 at once. Observations, the first and
/// output layers, biases, LayerNorm, activations, losses, targets and optimiser state stay fp32, so neither inputs
/// nor Q values nor log-probabilities are rounded to bf16.
enum class Precision { kFp32, kBf16 };
/// "fp32" | "bf16"; anything else is std::invalid_argument naming the value.
[[nodiscard]] Precision ParsePrecision(const std::string& name);
[[nodiscard]] const char* PrecisionName(Precision p);
/// Whether this CPU multiplies bf16 natively (AVX512-BF16 or AMX-BF16); elsewhere bf16 would be emulated (slower
/// than fp32), so callers fall back to fp32.
[[nodiscard]] bool CpuHasBf16();

/// What a training pass keeps for MlpImpl::Backward: per Linear its input (and, under bf16, its bf16 operands),
/// per hidden layer its LayerNorm input, mean and 1/std. One per network; each pass overwrites it.
struct MlpTape {
  std::vector<torch::Tensor> input, input_bf16, weight_bf16, pre_norm, mean, rstd;
};

/// Multi-layer perceptron with ReLU (SAC family) or tanh (PPO, spec §3.2) between layers and a linear output;
/// layer_norm puts a LayerNorm (with its affine weight and bias) after each hidden Linear.
///
/// Besides autograd (forward), a ReLU MLP has a hand-written training pass: ForwardTape runs the same kernels
/// without building a graph and keeps what Backward needs; Backward takes the loss's gradient with respect to the
/// output and writes every parameter's .grad (overwriting it) with the kernels autograd would call, in its operand
/// layouts, so the gradients are bit-identical to loss.backward()'s (tested). It saves the graph, the gradient
/// accumulations and their allocations: most of a training pass's non-GEMM time at these sizes (docs/learning.md).
class MlpImpl : public torch::nn::Module {
 public:
  MlpImpl(std::int64_t in, std::int64_t out, const std::vector<std::int64_t>& hidden, bool tanh = false,
          bool layer_norm = false);
  torch::Tensor forward(const torch::Tensor& x) { return forward(x, precision_); }
  torch::Tensor forward(const torch::Tensor& x, Precision p);
  /// The output of forward(x) without autograd, keeping in `tape` what Backward needs (ReLU MLPs only).
  torch::Tensor ForwardTape(const torch::Tensor& x, MlpTape& tape);
  /// Writes d loss / d parameter into every parameter's .grad, given d loss / d output of the pass on `tape`.
  void Backward(const MlpTape& tape, const torch::Tensor& grad_out);
  [[nodiscard]] bool tanh() const { return tanh_; }
  void set_precision(Precision p) { precision_ = p; }

 private:
  torch::Tensor ForwardBf16(torch::Tensor x);
  // Whether Linear k multiplies in bf16: the first and the last stay fp32.
  [[nodiscard]] bool Bf16Layer(std::size_t k) const {
    return precision_ == Precision::kBf16 && k > 0 && k + 1 < linear_.size();
  }

  bool tanh_;
  Precision precision_ = Precision::kFp32;
  torch::nn::Sequential net_;
  std::vector<torch::nn::Linear> linear_;   // the Linears of net_, in order (for the tape)
  std::vector<torch::nn::LayerNorm> norm_;  // its LayerNorms (empty without layer_norm)
};
TORCH_MODULE(Mlp);

/// A categorical policy evaluated on a batch.
struct PolicyOutput {
  torch::Tensor logits;     // [B, A]
  torch::Tensor log_probs;  // [B, A], log_softmax(logits)
  torch::Tensor probs;      // [B, A], exp(log_probs)
};

/// log_softmax then exp (never the log of a softmax; spec §0.5 rule 2).
[[nodiscard]] PolicyOutput PolicyFromLogits(const torch::Tensor& logits);
[[nodiscard]] PolicyOutput EvaluatePolicy(Mlp& actor, const torch::Tensor& obs);

/// Copies `from`'s parameters into `to` (same architecture).
void HardCopy(torch::nn::Module& to, const torch::nn::Module& from);

/// Module::load, but copying into the existing parameter tensors (Module::load replaces their storage, which would
/// cut them loose from a FlatParams buffer); a shape mismatch is an error naming the parameter.
void LoadInPlace(torch::nn::Module& m, torch::serialize::InputArchive& archive);

/// Throws std::runtime_error naming `name` and the parameter when one of `m`'s parameters holds NaN or infinity: a
/// loaded network must be finite (the loaders turn it into "corrupt checkpoint 'PATH': ...").
void RequireFiniteParameters(const torch::nn::Module& m, const std::string& name);

/// Sets requires_grad(false) on every parameter (target networks, frozen teachers).
void Freeze(torch::nn::Module& m);

}  // namespace sratrl::rl
