// The matrix products of one discrete SAC-Lag gradient step (the work of spec §2.6) and their floating-point
// operation count, for the benchmark's "multiple of the FLOP floor" and its GEMM-only replay.
#pragma once

#include <cstdint>
#include <vector>

namespace sratrl::rl {

/// One matrix product C[m, n] = A[m, k] · B[k, n] of the step, as autograd issues it for a Linear(in, out) on a
/// batch: the forward (m = batch, k = in, n = out), the weight gradient (m = out, k = batch, n = in) and the input
/// gradient (m = batch, k = out, n = in; never for the first layer, whose input needs none).
struct StepGemm {
  enum class Kind { kForward, kWeightGrad, kInputGrad };
  Kind kind;
  std::int64_t m, k, n;
  bool hidden_to_hidden;  // between two hidden layers: the products --precision bf16 rounds
  [[nodiscard]] double Flops() const { return 2.0 * static_cast<double>(m * k * n); }
};

/// Every product of one step, in the order the step issues them per network. Targets: actor, Q1', Q2', Qc' forward
/// on s'. Training passes: Q1, Q2, Qc, actor. Forward without grad on s: Q1, Q2, Qc (the post-update critics for
/// the actor loss).
[[nodiscard]] inline std::vector<StepGemm> SacLagStepGemms(std::int64_t batch, std::int64_t obs_dim,
                                                          std::int64_t actions,
                                                          const std::vector<std::int64_t>& hidden) {
  std::vector<std::int64_t> widths = {obs_dim};
  widths.insert(widths.end(), hidden.begin(), hidden.end());
  widths.push_back(actions);
  std::vector<StepGemm> gemms;
  auto pass = [&](bool train) {
    for (std::size_t l = 0; l + 1 < widths.size(); ++l) {
      const std::int64_t in = widths[l], out = widths[l + 1];
      const bool h2h = l > 0 && l + 2 < widths.size();
      gemms.push_back({StepGemm::Kind::kForward, batch, in, out, h2h});
      if (!train) continue;
      gemms.push_back({StepGemm::Kind::kWeightGrad, out, batch, in, h2h});
      if (l > 0) gemms.push_back({StepGemm::Kind::kInputGrad, batch, out, in, h2h});
    }
  };
  for (int k = 0; k < 4; ++k) pass(false);
  for (int k = 0; k < 4; ++k) pass(true);
  for (int k = 0; k < 3; ++k) pass(false);
  return gemms;
}

/// Multiply-adds counted as 2 FLOPs, GEMMs only (bias adds and activations are O(B H), not counted).
/// hidden_to_hidden_only counts only the products between hidden layers (those --precision bf16 rounds).
[[nodiscard]] inline double SacLagStepFlops(std::int64_t batch, std::int64_t obs_dim, std::int64_t actions,
                                            const std::vector<std::int64_t>& hidden,
                                            bool hidden_to_hidden_only = false) {
  double flops = 0;
  for (const StepGemm& g : SacLagStepGemms(batch, obs_dim, actions, hidden)) {
    if (!hidden_to_hidden_only || g.hidden_to_hidden) flops += g.Flops();
  }
  return flops;
}

}  // namespace sratrl::rl
