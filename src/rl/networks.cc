#include "sratrl/rl/networks.h"

#include <stdexcept>

namespace sratrl::rl {

MlpImpl::MlpImpl(std::int64_t in, std::int64_t out, const std::vector<std::int64_t>& hidden, bool tanh, bool layer_norm)
    : tanh_(tanh) {
  std::int64_t width = in;
  for (const std::int64_t h : hidden) {
    linear_.emplace_back(width, h);
    net_->push_back(linear_.back());
    if (layer_norm) {
      norm_.emplace_back(torch::nn::LayerNormOptions({h}));
      net_->push_back(norm_.back());
    }
    if (tanh) {
      net_->push_back(torch::nn::Tanh());
    } else {
      net_->push_back(torch::nn::ReLU());
    }
    width = h;
  }
  linear_.emplace_back(width, out);
  net_->push_back(linear_.back());
  register_module("net", net_);
}

torch::Tensor MlpImpl::ForwardTape(const torch::Tensor& x, MlpTape& tape) {
  TORCH_CHECK(!tanh_, "ForwardTape: ReLU MLPs only");
  torch::NoGradGuard no_grad;
  const std::size_t n = linear_.size();
  tape.input.resize(n);
  tape.input_bf16.resize(n);
  tape.weight_bf16.resize(n);
  tape.pre_norm.resize(norm_.size());
  tape.mean.resize(norm_.size());
  tape.rstd.resize(norm_.size());
  torch::Tensor h = x;
  for (std::size_t k = 0; k < n; ++k) {
    const torch::nn::LinearImpl& lin = *linear_[k];
    tape.input[k] = h;
    if (Bf16Layer(k)) {  // as ForwardBf16: the product in bf16, the bias added in fp32
      tape.input_bf16[k] = h.to(torch::kBFloat16);
      tape.weight_bf16[k] = lin.weight.to(torch::kBFloat16);
      h = torch::mm(tape.input_bf16[k], tape.weight_bf16[k].t()).to(torch::kFloat32) + lin.bias;
    } else {
      h = torch::addmm(lin.bias, h, lin.weight.t());  // what torch::linear calls for a 2-d input
    }
    if (k + 1 == n) break;
    if (!norm_.empty()) {
      const torch::nn::LayerNormImpl& ln = *norm_[k];
      tape.pre_norm[k] = h;
      std::tie(h, tape.mean[k], tape.rstd[k]) =
          at::native_layer_norm(h, ln.options.normalized_shape(), ln.weight, ln.bias, ln.options.eps());
    }
    h.relu_();  // its own output: ReLU's backward needs only that
  }
  return h;
}

namespace {
torch::Tensor& GradOf(const torch::Tensor& p) {
  auto& g = const_cast<torch::Tensor&>(p).mutable_grad();
  if (!g.defined()) g = torch::zeros_like(p);
  return g;
}
}  // namespace

void MlpImpl::Backward(const MlpTape& tape, const torch::Tensor& grad_out) {
  TORCH_CHECK(tape.input.size() == linear_.size(), "Backward: no ForwardTape of this network");
  torch::NoGradGuard no_grad;
  torch::Tensor d = grad_out;  // d loss / d (output of layer k)
  for (std::size_t k = linear_.size(); k-- > 0;) {
    const torch::nn::LinearImpl& lin = *linear_[k];
    if (k + 1 < linear_.size()) {
      d = at::threshold_backward(d, tape.input[k + 1], 0);
      if (!norm_.empty()) {
        const torch::nn::LayerNormImpl& ln = *norm_[k];
        auto [dx, dweight, dbias] =
            at::native_layer_norm_backward(d, tape.pre_norm[k], ln.options.normalized_shape(), tape.mean[k],
                                           tape.rstd[k], ln.weight, ln.bias, {true, true, true});
        GradOf(ln.weight).copy_(dweight);
        GradOf(ln.bias).copy_(dbias);
        d = dx;
      }
    }
    at::sum_out(GradOf(lin.bias), d, 0);
    if (Bf16Layer(k)) {  // autograd's order: the output's gradient cast to bf16, the products in bf16, cast back
      const torch::Tensor db = d.to(torch::kBFloat16);
      GradOf(lin.weight).copy_(torch::mm(tape.input_bf16[k].t(), db).t());
      if (k > 0) d = torch::mm(db, tape.weight_bf16[k]).to(torch::kFloat32);
    } else {
      at::mm_out(GradOf(lin.weight), d.t(), tape.input[k]);
      if (k > 0) d = torch::mm(d, lin.weight);
    }
  }
}

torch::Tensor MlpImpl::forward(const torch::Tensor& x, Precision p) {
  return p == Precision::kBf16 ? ForwardBf16(x) : net_->forward(x);
}

torch::Tensor MlpImpl::ForwardBf16(torch::Tensor x) {
  std::size_t k = 0;  // index of the next Linear
  for (torch::nn::AnyModule& layer : *net_) {
    const auto* linear = layer.ptr()->as<torch::nn::Linear>();
    if (linear != nullptr && k > 0 && k + 1 < linear_.size()) {
      // A hidden-to-hidden product in bf16; the casts are differentiable, so the master weights' gradients arrive
      // in fp32. The bias is added after the cast: bf16 reductions (its gradient) are slow on CPU.
      x = torch::linear(x.to(torch::kBFloat16), linear->weight.to(torch::kBFloat16)).to(torch::kFloat32) + linear->bias;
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

PolicyOutput PolicyFromLogits(const torch::Tensor& logits) {
  PolicyOutput out;
  out.logits = logits;
  out.log_probs = torch::log_softmax(out.logits, -1);
  out.probs = out.log_probs.exp();
  return out;
}

PolicyOutput EvaluatePolicy(Mlp& actor, const torch::Tensor& obs) { return PolicyFromLogits(actor->forward(obs)); }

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

void RequireFiniteParameters(const torch::nn::Module& m, const std::string& name) {
  torch::NoGradGuard no_grad;
  for (const auto& p : m.named_parameters()) {
    if (!torch::isfinite(p.value()).all().item<bool>()) {
      throw std::runtime_error("the " + name + " network's parameter '" + p.key() + "' holds NaN or infinite values");
    }
  }
}

void Freeze(torch::nn::Module& m) {
  for (auto& p : m.parameters()) p.set_requires_grad(false);
}

}  // namespace sratrl::rl
