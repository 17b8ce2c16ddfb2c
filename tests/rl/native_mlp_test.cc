// The native engine's networks (native_mlp.h) against the LibTorch path they replace (networks.h): on the same
// flat parameter buffer, the output and every parameter's gradient within stated tolerances, for each architecture
// the SAC family uses (with and without LayerNorm, 1-3 hidden layers, fp32 and bf16) and batch sizes from 1 to 256.
// The widths differ layer to layer (25-64-48-5) so that a transposed operand cannot pass, and the gradient buffer
// starts as NaN so that a gradient not written fails.
#include "sratrl/rl/native_mlp.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "sratrl/rl/flat_params.h"
#include "sratrl/rl/networks.h"

namespace sratrl::rl {
namespace {

using H = std::vector<std::int64_t>;

// max |a - b| / max |reference|: the error on the scale of what is compared.
double RelativeError(const torch::Tensor& a, const torch::Tensor& reference) {
  const double scale = reference.abs().max().item<double>();
  return (a - reference).abs().max().item<double>() / std::max(scale, 1e-30);
}

struct Case {
  H hidden;
  bool layer_norm;
  Precision precision;
  std::int64_t rows;
  [[nodiscard]] std::string Name() const {
    std::ostringstream s;
    s << 25;
    for (const auto h : hidden) s << '-' << h;
    s << "-5 " << (layer_norm ? "LN " : "") << PrecisionName(precision) << " rows " << rows;
    return s.str();
  }
};

// The reference's output and gradients (in .grad of its parameters, on the flat buffer) at precision p.
std::vector<torch::Tensor> ReferencePass(Mlp& m, FlatParams& flat, const torch::Tensor& x,
                                         const torch::Tensor& grad_out, Precision p) {
  m->set_precision(p);
  flat.ZeroGrad();
  const torch::Tensor out = m->forward(x);
  out.backward(grad_out);
  std::vector<torch::Tensor> r{out.detach().clone()};
  for (const auto& w : m->parameters()) r.push_back(w.grad().clone());
  return r;
}

// fp32: both engines sum the same products in another order (oneDNN's blocking, OpenBLAS's): ~1e-7 per value, a
// few ULPs after three layers; the bound is 1e-5 of each compared tensor's scale.
constexpr double kFp32Tolerance = 1e-5;
// bf16: the two engines round differently. LibTorch's path rounds each hidden product's output to bf16 (then adds
// the bias) and its backward rounds the products' gradients to bf16 as well; oneDNN rounds only the operands and
// returns every product in fp32. So the two bf16 results are further from each other (up to ~10 % of a gradient's
// scale at 64 rows) than either is from fp32, and the test asks of the native bf16 what matters: that it is at
// least as close to the fp32 result as LibTorch's bf16 path (within 25 %, plus the fp32 tolerance), below 2 % of
// each tensor's scale, and not fp32 in disguise.
constexpr double kBf16Slack = 1.25, kBf16Bound = 2e-2;

class NativeMlpTest : public ::testing::TestWithParam<Case> {};

TEST_P(NativeMlpTest, OutputAndEveryGradientMatchLibTorch) {
  const Case& c = GetParam();
  SCOPED_TRACE(c.Name());
  torch::manual_seed(11);
  Mlp reference(25, 5, c.hidden, /*tanh=*/false, c.layer_norm);
  FlatParams flat({reference.ptr().get()});
  {  // LayerNorm's affine parameters start at 1 and 0: make them act
    torch::NoGradGuard no_grad;
    for (auto& p : reference->parameters()) {
      if (p.dim() == 1) p.add_(0.3 * torch::randn_like(p));
    }
  }
  const torch::Tensor x = torch::randn({c.rows, 25}), grad_out = torch::randn({c.rows, 5});
  const bool bf16 = c.precision == Precision::kBf16;
  const std::vector<torch::Tensor> fp32 = ReferencePass(reference, flat, x, grad_out, Precision::kFp32);
  const std::vector<torch::Tensor> torch_bf16 =
      bf16 ? ReferencePass(reference, flat, x, grad_out, Precision::kBf16) : fp32;

  native::Mlp net({.in = 25, .out = 5, .hidden = c.hidden, .layer_norm = c.layer_norm, .bf16 = bf16});
  ASSERT_EQ(native::NumParameters(net.shape()), flat.data().numel());
  const float* params = flat.data().data_ptr<float>();
  const float* out = net.Forward(params, x.data_ptr<float>(), c.rows);
  torch::Tensor grads = torch::full({flat.data().numel()}, std::numeric_limits<float>::quiet_NaN());
  std::vector<torch::Tensor> mine{torch::from_blob(const_cast<float*>(out), {c.rows, 5}).clone()};
  net.Backward(params, grad_out.data_ptr<float>(), grads.data_ptr<float>());
  std::vector<std::string> names{"output"};
  std::int64_t at = 0;
  for (const auto& p : reference->named_parameters()) {
    mine.push_back(grads.narrow(0, at, p.value().numel()).view_as(p.value()));
    names.push_back(p.key());
    at += p.value().numel();
  }
  for (std::size_t k = 0; k < mine.size(); ++k) {
    SCOPED_TRACE(names[k]);
    ASSERT_TRUE(torch::isfinite(mine[k]).all().item<bool>()) << "not written";
    const double error = RelativeError(mine[k], fp32[k]);
    if (!bf16) {
      EXPECT_LT(error, kFp32Tolerance);
      continue;
    }
    EXPECT_LE(error, kBf16Slack * RelativeError(torch_bf16[k], fp32[k]) + kFp32Tolerance);
    EXPECT_LT(error, kBf16Bound);
  }
  if (bf16 && c.hidden.size() > 1) {
    EXPECT_GT(RelativeError(mine[0], fp32[0]), 1e-4) << "the products ran in fp32";
  }
}

INSTANTIATE_TEST_SUITE_P(
    Architectures, NativeMlpTest,
    ::testing::Values(Case{H{64, 48}, true, Precision::kFp32, 256}, Case{H{64, 48}, false, Precision::kFp32, 256},
                      Case{H{64}, true, Precision::kFp32, 7}, Case{H{64, 48, 32}, true, Precision::kFp32, 1},
                      Case{H{64, 48, 32}, false, Precision::kFp32, 33}, Case{H{256, 256}, true, Precision::kFp32, 256},
                      Case{H{64, 48}, true, Precision::kBf16, 256}, Case{H{64, 48, 32}, false, Precision::kBf16, 64}),
    [](const auto& p) { return "case" + std::to_string(p.index); });

// The parameters are read from the caller's buffer on every pass (a network and its target share a plan), and a
// new batch size builds a new plan.
TEST(NativeMlpPlanTest, EachPassReadsTheCurrentParametersAtAnyBatchSize) {
  torch::manual_seed(12);
  Mlp a(25, 5, H{32, 16}, false, true), b(25, 5, H{32, 16}, false, true);
  FlatParams fa({a.ptr().get()}), fb({b.ptr().get()});
  native::Mlp net({.in = 25, .out = 5, .hidden = H{32, 16}, .layer_norm = true});
  torch::NoGradGuard no_grad;
  for (const std::int64_t rows : {8, 3, 8}) {
    const torch::Tensor x = torch::randn({rows, 25});
    for (auto* pair : {&fa, &fb}) {
      Mlp& m = pair == &fa ? a : b;
      const float* out = net.Forward(pair->data().data_ptr<float>(), x.data_ptr<float>(), rows);
      EXPECT_LT(RelativeError(torch::from_blob(const_cast<float*>(out), {rows, 5}), m->forward(x)), 1e-5);
    }
  }
}

TEST(NativeMlpPlanTest, BackwardBeforeAnyForwardIsAnError) {
  native::Mlp net({.in = 3, .out = 2, .hidden = H{4}});
  std::vector<float> params(static_cast<std::size_t>(native::NumParameters(net.shape()))), grads(params.size());
  const std::vector<float> g(2);
  EXPECT_THROW(net.Backward(params.data(), g.data(), grads.data()), std::logic_error);
}

}  // namespace
}  // namespace sratrl::rl
