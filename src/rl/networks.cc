#include "sratrl/rl/networks.h"

namespace sratrl::rl {

MlpImpl::MlpImpl(std::int64_t in, std::int64_t out, const std::vector<std::int64_t>& hidden, bool tanh,
                 bool layer_norm)
    : tanh_(tanh) {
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

torch::Tensor MlpImpl::forward(const torch::Tensor& x) { return net_->forward(x); }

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
