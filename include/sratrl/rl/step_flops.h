// Floating-point operation count of one discrete SAC-Lag gradient step (the work of spec §2.6), for the
// benchmark's "multiple of the FLOP floor".
#pragma once

#include <cstdint>
#include <vector>

namespace sratrl::rl {

/// Multiply-adds counted as 2 FLOPs, GEMMs only (bias adds and activations are O(B H), not counted). A training
/// pass of an MLP = forward + weight gradients + input gradients of every layer but the first.
/// hidden_to_hidden_only counts only the products between hidden layers (those --precision bf16 rounds).
[[nodiscard]] inline double SacLagStepFlops(std::int64_t batch, std::int64_t obs_dim, std::int64_t actions,
                                            const std::vector<std::int64_t>& hidden,
                                            bool hidden_to_hidden_only = false) {
  std::vector<std::int64_t> widths = {obs_dim};
  widths.insert(widths.end(), hidden.begin(), hidden.end());
  widths.push_back(actions);
  double fwd = 0, train = 0;
  for (std::size_t l = 0; l + 1 < widths.size(); ++l) {
    if (hidden_to_hidden_only && (l == 0 || l + 2 == widths.size())) continue;
    const double gemm = 2.0 * static_cast<double>(batch * widths[l] * widths[l + 1]);
    fwd += gemm;
    train += gemm * (l == 0 ? 2 : 3);
  }
  // Targets: actor, Q1', Q2', Qc' forward on s'. Training passes: Q1, Q2, Qc, actor. Forward without grad on s:
  // Q1, Q2, Qc (post-update critics for the actor loss).
  return 4 * fwd + 4 * train + 3 * fwd;
}

}  // namespace sratrl::rl
