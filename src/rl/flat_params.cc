#include "sratrl/rl/flat_params.h"

#include <algorithm>
#include <cmath>

#include "vector_clones.h"

namespace sratrl::rl {
namespace {

// Eight partial sums (a vector's lanes) in double: the strict floating-point order of one running sum would be a
// chain of dependent additions, one per element.
SRATRL_VECTOR_CLONES double SumOfSquares(const float* x, std::int64_t n) {
  double part[8] = {};
  std::int64_t i = 0;
  for (; i + 8 <= n; i += 8) {
    for (int l = 0; l < 8; ++l) part[l] += static_cast<double>(x[i + l]) * x[i + l];
  }
  for (; i < n; ++i) part[0] += static_cast<double>(x[i]) * x[i];
  double sum = 0;
  for (const double p : part) sum += p;
  return sum;
}

SRATRL_VECTOR_CLONES void Scale(float* x, std::int64_t n, float s) {
  for (std::int64_t i = 0; i < n; ++i) x[i] *= s;
}

SRATRL_VECTOR_CLONES void Blend(float* to, const float* from, std::int64_t n, float keep, float take) {
  for (std::int64_t i = 0; i < n; ++i) to[i] = to[i] * keep + from[i] * take;
}

SRATRL_VECTOR_CLONES void AdamLoop(float* p, float* m, float* v, const float* g, std::int64_t n, float b1, float c1,
                                   float b2, float c2, float root2, float eps, float step) {
  for (std::int64_t i = 0; i < n; ++i) {
    m[i] = m[i] * b1 + g[i] * c1;
    v[i] = v[i] * b2 + g[i] * g[i] * c2;
    p[i] += step * (m[i] / (std::sqrt(v[i]) / root2 + eps));
  }
}

}  // namespace

FlatParams::FlatParams(const std::vector<torch::nn::Module*>& modules) {
  std::vector<torch::Tensor> params;
  bool trainable = false;
  offsets_.push_back(0);
  for (torch::nn::Module* m : modules) {
    for (const torch::Tensor& p : m->parameters()) {
      TORCH_CHECK(p.scalar_type() == torch::kFloat32 && p.is_contiguous(), "FlatParams: contiguous float32 only");
      params.push_back(p);
      trainable = trainable || p.requires_grad();
    }
    std::int64_t size = offsets_.back();
    for (const torch::Tensor& p : m->parameters()) size += p.numel();
    offsets_.push_back(size);
  }
  data_ = torch::empty({offsets_.back()}, torch::kFloat32);
  grad_ = torch::zeros({trainable ? offsets_.back() : 0}, torch::kFloat32);  // targets keep no gradient
  torch::NoGradGuard no_grad;
  std::int64_t at = 0;
  for (torch::Tensor& p : params) {
    const std::int64_t n = p.numel();
    torch::Tensor view = data_.narrow(0, at, n).view(p.sizes());
    view.copy_(p);
    p.set_data(view);
    if (p.requires_grad()) p.mutable_grad() = grad_.narrow(0, at, n).view(p.sizes());
    at += n;
  }
}

torch::Tensor FlatParams::DataOf(std::size_t k) const {
  return data_.narrow(0, offsets_.at(k), offsets_.at(k + 1) - offsets_.at(k));
}

torch::Tensor FlatParams::GradOf(std::size_t k) const {
  return grad_.narrow(0, offsets_.at(k), offsets_.at(k + 1) - offsets_.at(k));
}

void FlatParams::ClipGradNorm(std::size_t k, double max_norm, bool fused) {
  torch::Tensor g = GradOf(k);
  if (!fused) {
    g.mul_((max_norm / (g.norm() + 1e-6)).clamp_max(1.0));
    return;
  }
  float* x = g.data_ptr<float>();
  const auto scale = static_cast<float>(std::min(1.0, max_norm / (std::sqrt(SumOfSquares(x, g.numel())) + 1e-6)));
  if (scale != 1.0f) Scale(x, g.numel(), scale);
}

void PolyakUpdate(FlatParams& to, const FlatParams& from, double tau, bool fused) {
  TORCH_CHECK(to.data().numel() == from.data().numel(), "PolyakUpdate: different architectures");
  torch::NoGradGuard no_grad;
  if (!fused) {
    to.data().mul_(1 - tau).add_(from.data(), tau);
    return;
  }
  Blend(to.data().data_ptr<float>(), from.data().data_ptr<float>(), to.data().numel(), static_cast<float>(1 - tau),
        static_cast<float>(tau));
}

FlatAdam::FlatAdam(FlatParams& params, double lr, double eps, double beta1, double beta2)
    : params_(params),
      lr_(lr),
      eps_(eps),
      beta1_(beta1),
      beta2_(beta2),
      exp_avg_(torch::zeros_like(params.data())),
      exp_avg_sq_(torch::zeros_like(params.data())) {}

void FlatAdam::Step(bool fused) {
  // The operator sequence of LibTorch 1.13's Adam::step, so that results equal it bit for bit (tested).
  torch::NoGradGuard no_grad;
  ++step_;
  const double bias_correction1 = 1 - std::pow(beta1_, static_cast<double>(step_));
  const double bias_correction2 = 1 - std::pow(beta2_, static_cast<double>(step_));
  const torch::Tensor& grad = params_.grad();
  if (fused) {
    const float* g = grad.data_ptr<float>();
    float *m = exp_avg_.data_ptr<float>(), *v = exp_avg_sq_.data_ptr<float>(), *p = params_.data().data_ptr<float>();
    const auto b1 = static_cast<float>(beta1_), b2 = static_cast<float>(beta2_);
    const auto c1 = static_cast<float>(1 - beta1_), c2 = static_cast<float>(1 - beta2_);
    const auto root2 = static_cast<float>(std::sqrt(bias_correction2)), eps = static_cast<float>(eps_);
    const auto step = static_cast<float>(-lr_ / bias_correction1);
    AdamLoop(p, m, v, g, grad.numel(), b1, c1, b2, c2, root2, eps, step);
    return;
  }
  exp_avg_.mul_(beta1_).add_(grad, 1 - beta1_);
  exp_avg_sq_.mul_(beta2_).addcmul_(grad, grad, 1 - beta2_);
  const torch::Tensor denom = (exp_avg_sq_.sqrt() / std::sqrt(bias_correction2)).add_(eps_);
  params_.data().addcdiv_(exp_avg_, denom, -lr_ / bias_correction1);
}

void FlatAdam::Save(torch::serialize::OutputArchive& archive, const std::string& prefix) const {
  archive.write(prefix + "_exp_avg", exp_avg_);
  archive.write(prefix + "_exp_avg_sq", exp_avg_sq_);
  archive.write(prefix + "_step", torch::tensor(step_, torch::kInt64));
}

void FlatAdam::Load(torch::serialize::InputArchive& archive, const std::string& prefix, const std::string& legacy_name,
                    const std::vector<torch::Tensor>& legacy_params) {
  torch::NoGradGuard no_grad;
  torch::Tensor step;
  if (archive.try_read(prefix + "_step", step)) {
    step_ = step.item<std::int64_t>();
    for (torch::Tensor* state : {&exp_avg_, &exp_avg_sq_}) {
      torch::Tensor t;  // read needs an undefined tensor: it replaces a defined one's storage
      archive.read(prefix + (state == &exp_avg_ ? "_exp_avg" : "_exp_avg_sq"), t);
      TORCH_CHECK(t.numel() == state->numel(), "checkpoint: optimiser state '", prefix, "' has the wrong size");
      state->copy_(t);
    }
    return;
  }
  // Older checkpoint: a per-tensor torch::optim::Adam over the same parameters, in the same order.
  torch::optim::Adam legacy(legacy_params, torch::optim::AdamOptions(lr_).eps(eps_));
  torch::serialize::InputArchive sub;
  archive.read(legacy_name, sub);
  legacy.load(sub);
  exp_avg_.zero_();
  exp_avg_sq_.zero_();
  step_ = 0;
  std::int64_t at = 0;
  for (const torch::Tensor& p : legacy_params) {
    const std::int64_t n = p.numel();
    const auto it = legacy.state().find(c10::guts::to_string(p.unsafeGetTensorImpl()));
    if (it != legacy.state().end()) {
      const auto& s = static_cast<const torch::optim::AdamParamState&>(*it->second);
      exp_avg_.narrow(0, at, n).copy_(s.exp_avg().reshape({-1}));
      exp_avg_sq_.narrow(0, at, n).copy_(s.exp_avg_sq().reshape({-1}));
      step_ = s.step();
    }
    at += n;
  }
  TORCH_CHECK(at == exp_avg_.numel(), "checkpoint: optimiser '", legacy_name, "' is for other parameters");
}

}  // namespace sratrl::rl
