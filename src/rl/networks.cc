#include "sratrl/rl/networks.h"

#include <stdexcept>

namespace sratrl::rl {

MlpImpl::MlpImpl(std::int64_t in, std::int64_t out, const std::vector<std::int64_t>& hidden, bool tanh,
                 bool layer_norm)
    : tanh_(tanh), linears_(hidden.size() + 1) {
  std::int64_t width = in;
  for (const std::int64_t h : hidden) {
    net_->push_back(torch::nn::Linear(width, h));
    if (layer_norm) net_->push_back(torch::nn::LayerNorm(torch::nn::LayerNormOptions({h})));
    if (tanh) {
      net_->push_back(torch::nn::Tanh());
    } else {
      net_->push_back(torch::nn::ReLU());
    }
    width = h;
  }
  net_->push_back(torch::nn::Linear(width, out));
  register_module("net", net_);
}

torch::Tensor MlpImpl::forward(const torch::Tensor& x, Precision p) {
  return p == Precision::kBf16 ? ForwardBf16(x) : net_->forward(x);
}

torch::Tensor MlpImpl::ForwardBf16(torch::Tensor x) {
  std::size_t k = 0;  // index of the next Linear
  for (torch::nn::AnyModule& layer : *net_) {
    const auto* linear = layer.ptr()->as<torch::nn::Linear>();
    if (linear != nullptr && k > 0 && k + 1 < linears_) {
      // A hidden-to-hidden product in bf16; the casts are differentiable, so the master weights' gradients arrive
      // in fp32. The bias is added after the cast: bf16 reductions (its gradient) are slow on CPU.
      x = torch::linear(x.to(torch::kBFloat16), linear->weight.to(torch::kBFloat16)).to(torch::kFloat32) +
          linear->bias;
    } else {
      x = layer.forward(x);
    }
    k += linear != nullptr ? 1 : 0;
  }
  return x;
}

Precision ParsePrecision(const std::string& name) {
  if (name == "fp32") return Precision::kFp32;
  if (name == "bf16") return Precision::kBf16;
  throw std::invalid_argument("unknown precision '" + name + "' (fp32 or bf16)");
}

const char* PrecisionName(Precision p) { return p == Precision::kBf16 ? "bf16" : "fp32"; }

bool CpuHasBf16() {
#if defined(__x86_64__) && defined(__clang__)
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx512bf16") != 0;
#elif defined(__x86_64__) && defined(__GNUC__)
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx512bf16") != 0 || __builtin_cpu_supports("amx-bf16") != 0;
#else
  return false;
#endif
}

PolicyOutput EvaluatePolicy(Mlp& actor, const torch::Tensor& obs) {
  PolicyOutput out;
  out.logits = actor->forward(obs);
  out.log_probs = torch::log_softmax(out.logits, -1);
  out.probs = out.log_probs.exp();
  return out;
}

void HardCopy(torch::nn::Module& to, const torch::nn::Module& from) {
  torch::NoGradGuard no_grad;
  const auto src = from.parameters();
  auto dst = to.parameters();
  TORCH_CHECK(src.size() == dst.size(), "HardCopy: different architectures");
  for (std::size_t i = 0; i < src.size(); ++i) dst[i].copy_(src[i]);
}

void LoadInPlace(torch::nn::Module& m, torch::serialize::InputArchive& archive) {
  torch::NoGradGuard no_grad;
  for (auto& p : m.named_parameters(/*recurse=*/false)) {
    torch::Tensor t;
    archive.read(p.key(), t);
    TORCH_CHECK(t.sizes() == p.value().sizes(), "parameter '", p.key(), "' has shape ", t.sizes(), ", expected ",
                p.value().sizes());
    p.value().copy_(t);
  }
  for (const auto& child : m.named_children()) {
    if (!child.value()->is_serializable()) continue;
    torch::serialize::InputArchive sub;
    archive.read(child.key(), sub);
    LoadInPlace(*child.value(), sub);
  }
}

void Freeze(torch::nn::Module& m) {
  for (auto& p : m.parameters()) p.set_requires_grad(false);
}

}  // namespace sratrl::rl
