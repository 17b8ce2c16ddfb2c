// The MLPs' bf16 mode (networks.h): which products it rounds, how close it stays to fp32, where gradients land;
// the step's product list of the benchmark (step_flops.h).
#include "sratrl/rl/networks.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "sratrl/rl/step_flops.h"

namespace sratrl::rl {
namespace {

double MaxAbs(const torch::Tensor& t) { return t.abs().max().item<double>(); }

TEST(MlpPrecisionTest, Bf16ForwardStaysWithinBf16RoundingOfFp32) {
  torch::manual_seed(3);
  Mlp m(25, 5, std::vector<std::int64_t>{256, 256}, /*tanh=*/false, /*layer_norm=*/true);
  const torch::Tensor x = torch::randn({64, 25});
  torch::NoGradGuard no_grad;
  const torch::Tensor fp32 = m->forward(x, Precision::kFp32), bf16 = m->forward(x, Precision::kBf16);
  EXPECT_EQ(bf16.scalar_type(), torch::kFloat32) << "outputs return to fp32";
  const double diff = MaxAbs(bf16 - fp32), scale = MaxAbs(fp32);
  EXPECT_GT(diff, 0.0) << "the hidden product did not run in bf16";
  // bf16 keeps 8 significant bits (relative rounding 2^-9 per operand); summed over 256 terms of mixed sign the
  // output error stays around 1e-3 of its scale.
  EXPECT_LT(diff, 1e-2 * scale) << diff << " vs " << scale;
}

TEST(MlpPrecisionTest, Bf16LeavesTheFirstAndOutputLayersInFp32) {
  // With one hidden layer there is no hidden-to-hidden product: bf16 mode is fp32, bit for bit.
  torch::manual_seed(4);
  Mlp m(25, 5, std::vector<std::int64_t>{256}, false, true);
  const torch::Tensor x = torch::randn({16, 25});
  torch::NoGradGuard no_grad;
  EXPECT_TRUE(torch::equal(m->forward(x, Precision::kFp32), m->forward(x, Precision::kBf16)));
}

TEST(MlpPrecisionTest, Bf16GradientsReachTheFp32MasterWeights) {
  torch::manual_seed(5);
  Mlp m(25, 5, std::vector<std::int64_t>{128, 128}, false, false);
  const torch::Tensor x = torch::randn({64, 25});
  auto grads = [&](Precision p) {
    m->zero_grad();
    m->forward(x, p).square().mean().backward();
    std::vector<torch::Tensor> g;
    for (const auto& w : m->parameters()) {
      EXPECT_TRUE(w.grad().defined());
      EXPECT_EQ(w.grad().scalar_type(), torch::kFloat32);
      g.push_back(w.grad().clone());
    }
    return g;
  };
  const auto g32 = grads(Precision::kFp32), g16 = grads(Precision::kBf16);
  ASSERT_EQ(g32.size(), g16.size());
  for (std::size_t k = 0; k < g32.size(); ++k) {
    const double cosine = (g32[k] * g16[k]).sum().item<double>() / (g32[k].norm() * g16[k].norm()).item<double>();
    EXPECT_GT(cosine, 0.999) << "parameter " << k;
  }
}

// The hand-written training pass (ForwardTape + Backward) against autograd through the same network: the output
// and every parameter's gradient bit for bit, with and without LayerNorm, in both precisions. The widths differ
// (25-64-48-5) so that a transposed operand cannot pass; .grad starts as NaN so that a gradient not written fails.
TEST(MlpTapeTest, HandBackwardGivesAutogradsOutputAndGradientsBitForBit) {
  for (const bool layer_norm : {true, false}) {
    for (const Precision p : {Precision::kFp32, Precision::kBf16}) {
      SCOPED_TRACE(std::string(PrecisionName(p)) + (layer_norm ? " layer norm" : " no layer norm"));
      torch::manual_seed(6);
      Mlp m(25, 5, std::vector<std::int64_t>{64, 48}, false, layer_norm);
      m->set_precision(p);
      const torch::Tensor x = torch::randn({32, 25}), grad_out = torch::randn({32, 5});
      m->zero_grad();
      const torch::Tensor out = m->forward(x);
      out.backward(grad_out);
      std::vector<torch::Tensor> expected;
      for (const auto& w : m->parameters()) expected.push_back(w.grad().clone());
      for (auto& w : m->parameters()) w.mutable_grad().fill_(std::nan(""));
      MlpTape tape;
      const torch::Tensor hand = m->ForwardTape(x, tape);
      EXPECT_FALSE(hand.requires_grad()) << "no graph";
      EXPECT_TRUE(torch::equal(hand, out.detach()));
      m->Backward(tape, grad_out);
      const auto params = m->named_parameters();
      ASSERT_EQ(params.size(), expected.size());
      for (std::size_t k = 0; k < params.size(); ++k) {
        EXPECT_TRUE(torch::equal(params[k].value().grad(), expected[k])) << params[k].key();
      }
    }
  }
}

TEST(MlpTapeTest, TanhNetworksAndABackwardWithoutItsForwardAreRefused) {
  Mlp ppo(4, 5, std::vector<std::int64_t>{8}, /*tanh=*/true);
  MlpTape tape;
  EXPECT_THROW((void)ppo->ForwardTape(torch::zeros({2, 4}), tape), c10::Error);
  Mlp m(4, 5, std::vector<std::int64_t>{8});
  EXPECT_THROW(m->Backward(MlpTape{}, torch::zeros({2, 5})), c10::Error);
}

TEST(MlpPrecisionTest, NamesParseAndUnknownOnesAreRefused) {
  EXPECT_EQ(ParsePrecision("fp32"), Precision::kFp32);
  EXPECT_EQ(ParsePrecision("bf16"), Precision::kBf16);
  EXPECT_STREQ(PrecisionName(Precision::kBf16), "bf16");
  EXPECT_THROW((void)ParsePrecision("fp16"), std::invalid_argument);
}

// The step's product list (the benchmark's GEMM-only replay) against the closed form of its FLOPs: widths 25-256-256-5,
// B = 256. A forward pass costs 2B(25·256 + 256² + 256·5) = 37,486,592; a training pass adds the weight gradients
// of all three layers and the input gradients of the last two: 109,182,976. The step: 7 forward-only passes and 4
// training passes.
TEST(StepFlopsTest, ProductsOfOneStepSumToTheClosedForm) {
  const std::vector<std::int64_t> hidden = {256, 256};
  const std::vector<StepGemm> gemms = SacLagStepGemms(256, 25, 5, hidden);
  EXPECT_EQ(gemms.size(), 7u * 3u + 4u * 8u);
  EXPECT_DOUBLE_EQ(SacLagStepFlops(256, 25, 5, hidden), 7 * 37486592.0 + 4 * 109182976.0);
  // Only the 256×256 layer is hidden-to-hidden: 2B·256² per product, 7 forwards + 4 × 3 training products.
  EXPECT_DOUBLE_EQ(SacLagStepFlops(256, 25, 5, hidden, true), (7 + 4 * 3) * 2.0 * 256 * 256 * 256);
  for (const StepGemm& g : gemms) {
    EXPECT_FALSE(g.kind == StepGemm::Kind::kInputGrad && g.n == 25) << "the observation needs no gradient";
  }
}

}  // namespace
}  // namespace sratrl::rl
