// Flat parameter buffers and FlatAdam: the same learning as LibTorch's per-tensor modules and Adam.
#include "sratrl/rl/flat_params.h"

#include <gtest/gtest.h>

#include <sstream>

#include "sratrl/rl/networks.h"

namespace sratrl::rl {
namespace {

using H = std::vector<std::int64_t>;

torch::Tensor Loss(Mlp& net, const torch::Tensor& x) { return net->forward(x).square().mean(); }

TEST(FlatParamsTest, ParametersAreViewsAndBackwardAccumulatesIntoTheGradientBuffer) {
  torch::manual_seed(3);
  Mlp a(4, 5, H{8, 8}), b(4, 5, H{8, 8});
  const torch::Tensor before = a->parameters()[0].clone();
  FlatParams flat({a.ptr().get(), b.ptr().get()});
  EXPECT_TRUE(torch::equal(a->parameters()[0], before));  // values kept when moved into the buffer
  EXPECT_EQ(flat.data().numel(), 2 * (4 * 8 + 8 + 8 * 8 + 8 + 8 * 5 + 5));
  {
    torch::NoGradGuard no_grad;
    flat.DataOf(1).fill_(0.25f);
  }
  for (const auto& p : b->parameters()) EXPECT_TRUE(torch::all(p == 0.25f).item<bool>());
  flat.ZeroGrad();
  Loss(a, torch::ones({3, 4})).backward();
  EXPECT_GT(flat.GradOf(0).abs().sum().item<double>(), 0.0);
  EXPECT_EQ(flat.GradOf(1).abs().sum().item<double>(), 0.0);
  EXPECT_TRUE(torch::equal(flat.GradOf(0).narrow(0, 0, 32), a->parameters()[0].grad().reshape({-1})));
}

TEST(FlatParamsTest, FlatAdamEqualsTorchAdamBitForBit) {
  torch::manual_seed(7);
  Mlp reference(4, 5, H{16, 16}), flat_net(4, 5, H{16, 16});
  HardCopy(*flat_net, *reference);
  FlatParams flat({flat_net.ptr().get()});
  torch::optim::Adam adam(reference->parameters(), torch::optim::AdamOptions(1e-2).eps(1e-4));
  FlatAdam flat_adam(flat, 1e-2, 1e-4);
  for (int step = 0; step < 25; ++step) {
    const torch::Tensor x = torch::randn({8, 4});
    adam.zero_grad();
    Loss(reference, x).backward();
    adam.step();
    flat.ZeroGrad();
    Loss(flat_net, x).backward();
    flat_adam.Step();
  }
  const auto p = reference->parameters(), q = flat_net->parameters();
  for (std::size_t i = 0; i < p.size(); ++i) EXPECT_TRUE(torch::equal(p[i], q[i])) << "parameter " << i;
}

TEST(FlatParamsTest, ClipGradNormScalesOnlyTheNamedNetworkAndOnlyAboveTheLimit) {
  torch::manual_seed(1);
  Mlp a(4, 5, H{8}), b(4, 5, H{8});
  FlatParams flat({a.ptr().get(), b.ptr().get()});
  flat.ZeroGrad();
  (1e3 * (Loss(a, torch::ones({2, 4})) + Loss(b, torch::ones({2, 4})))).backward();
  const double norm_b = flat.GradOf(1).norm().item<double>();
  ASSERT_GT(flat.GradOf(0).norm().item<double>(), 1.0);
  flat.ClipGradNorm(0, 1.0);
  EXPECT_NEAR(flat.GradOf(0).norm().item<double>(), 1.0, 1e-5);
  EXPECT_EQ(flat.GradOf(1).norm().item<double>(), norm_b);
  flat.ClipGradNorm(0, 10.0);  // below the limit: unchanged
  EXPECT_NEAR(flat.GradOf(0).norm().item<double>(), 1.0, 1e-5);
}

TEST(FlatParamsTest, StateFromATorchAdamCheckpointContinuesIdentically) {
  torch::manual_seed(11);
  Mlp reference(4, 5, H{16}), flat_net(4, 5, H{16});
  HardCopy(*flat_net, *reference);
  torch::optim::Adam adam(reference->parameters(), torch::optim::AdamOptions(1e-2).eps(1e-4));
  std::vector<torch::Tensor> xs;
  for (int k = 0; k < 10; ++k) xs.push_back(torch::randn({8, 4}));
  for (int k = 0; k < 5; ++k) {
    adam.zero_grad();
    Loss(reference, xs[static_cast<std::size_t>(k)]).backward();
    adam.step();
  }
  // An old-format checkpoint: the torch optimiser's archive under its name.
  torch::serialize::OutputArchive out, sub;
  adam.save(sub);
  out.write("opt_net", sub);
  std::stringstream stream;
  out.save_to(stream);
  HardCopy(*flat_net, *reference);
  FlatParams flat({flat_net.ptr().get()});
  FlatAdam flat_adam(flat, 1e-2, 1e-4);
  torch::serialize::InputArchive in;
  in.load_from(stream);
  flat_adam.Load(in, "adam_net", "opt_net", flat_net->parameters());
  for (int k = 5; k < 10; ++k) {
    adam.zero_grad();
    Loss(reference, xs[static_cast<std::size_t>(k)]).backward();
    adam.step();
    flat.ZeroGrad();
    Loss(flat_net, xs[static_cast<std::size_t>(k)]).backward();
    flat_adam.Step();
  }
  const auto p = reference->parameters(), q = flat_net->parameters();
  for (std::size_t i = 0; i < p.size(); ++i) EXPECT_TRUE(torch::equal(p[i], q[i])) << "parameter " << i;
}

TEST(FlatParamsTest, LoadInPlaceKeepsTheBufferAndRejectsAnotherShape) {
  torch::manual_seed(2);
  Mlp source(4, 5, H{8}), target(4, 5, H{8}), wider(4, 5, H{9});
  FlatParams flat({target.ptr().get()});
  torch::serialize::OutputArchive out;
  source->save(out);
  std::stringstream stream;
  out.save_to(stream);
  torch::serialize::InputArchive in;
  in.load_from(stream);
  LoadInPlace(*target, in);
  EXPECT_TRUE(torch::equal(flat.DataOf(0).narrow(0, 0, 32), source->parameters()[0].reshape({-1})));
  std::stringstream again;
  out.save_to(again);
  torch::serialize::InputArchive in2;
  in2.load_from(again);
  EXPECT_THROW(LoadInPlace(*wider, in2), c10::Error);
}

// The native engine's fused loops against the operator sequences they replace, on the same buffers: Adam over many
// steps (its bias corrections), the clip on a gradient above and below the bound, Polyak. Equal to rounding (the
// reference's vectorised kernels may contract or order the same arithmetic differently): 1e-6 of the scale; the
// clip's 1e-5 because the reference sums the squared norm of 4.8k values in float (~sqrt(n) eps = 4e-6 relative),
// the fused loop in double.
TEST(FlatParamsTest, FusedAdamClipAndPolyakEqualTheOperatorSequencesToRounding) {
  torch::manual_seed(9);
  Mlp a(4, 5, H{64, 64}), b(4, 5, H{64, 64}), ta(4, 5, H{64, 64}), tb(4, 5, H{64, 64});
  HardCopy(*b, *a);
  HardCopy(*ta, *a);
  HardCopy(*tb, *a);
  FlatParams fa({a.ptr().get()}), fb({b.ptr().get()}), target_a({ta.ptr().get()}), target_b({tb.ptr().get()});
  FlatAdam adam_a(fa, 1e-2, 1e-4), adam_b(fb, 1e-2, 1e-4);
  auto close = [](const torch::Tensor& x, const torch::Tensor& y) {
    return ((x - y).abs().max() / y.abs().max()).item<double>();
  };
  for (int k = 0; k < 25; ++k) {
    const torch::Tensor x = torch::randn({16, 4}) * (k % 2 == 0 ? 1.0 : 100.0);  // odd steps: clipped
    for (auto* pair : {&fa, &fb}) {
      pair->ZeroGrad();
      Loss(pair == &fa ? a : b, x).backward();
    }
    ASSERT_LT(close(fb.grad(), fa.grad()), 1e-5) << "step " << k;
    fa.ClipGradNorm(0, 1.0);
    fb.ClipGradNorm(0, 1.0, /*fused=*/true);
    EXPECT_LT(close(fb.grad(), fa.grad()), 1e-5) << "clip, step " << k;
    adam_a.Step();
    adam_b.Step(/*fused=*/true);
    EXPECT_LT(close(fb.data(), fa.data()), 1e-6) << "Adam, step " << k;
    PolyakUpdate(target_a, fa, 0.05);
    PolyakUpdate(target_b, fb, 0.05, /*fused=*/true);
    EXPECT_LT(close(target_b.data(), target_a.data()), 1e-6) << "Polyak, step " << k;
  }
  EXPECT_GT(close(fa.data(), target_a.data()), 1e-3) << "the networks moved";
}

}  // namespace
}  // namespace sratrl::rl
