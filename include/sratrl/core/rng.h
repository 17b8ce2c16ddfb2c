// NumPy-compatible random numbers: SeedSequence + PCG64 + Generator draws.
//
// highway-env seeds its traffic with `np.random.default_rng(seed)`; reproducing that stream bit for bit is
// what makes `reset(seed)` build the same initial traffic as highway-env (spec §11).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace sratrl {

// GCC/Clang 128-bit integer (PCG64's state); __extension__ keeps -Wpedantic quiet.
__extension__ typedef unsigned __int128 Uint128;

/// NumPy's SeedSequence (pool of 4 uint32) for a non-negative integer seed without spawn key.
class SeedSequence {
 public:
  explicit SeedSequence(std::uint64_t seed);
  /// `generate_state(4, np.uint64)`.
  [[nodiscard]] std::array<std::uint64_t, 4> GenerateState4() const;

 private:
  std::array<std::uint32_t, 4> pool_{};
};

/// NumPy's PCG64 bit generator wrapped with the `Generator` methods highway-env uses.
class Pcg64 {
 public:
  /// Same stream as `np.random.default_rng(seed)`.
  explicit Pcg64(std::uint64_t seed);

  std::uint64_t NextUint64();
  /// Low half of a fresh 64-bit output; the high half is kept for the next call (NumPy's buffering).
  std::uint32_t NextUint32();
  /// `(next_uint64 >> 11) * 2^-53`, in [0, 1).
  double NextDouble();
  /// `Generator.uniform(lo, hi)` = lo + (hi - lo) * NextDouble().
  double Uniform(double lo, double hi);
  /// `Generator.integers(0, n)` for n >= 1 (Lemire's method on 32-bit draws; n == 1 draws nothing).
  std::int64_t Integers(std::int64_t n);
  /// `Generator.standard_normal()`: numpy's 256-layer ziggurat (one 64-bit word for 99 % of draws; the wedge and the
  /// tail take fresh doubles). Leaves the 32-bit buffer alone.
  double StandardNormal();
  /// `Generator.normal(loc, scale)` = loc + scale * StandardNormal().
  double Normal(double loc, double scale);
  /// `Generator.choice(n, k, replace=False)` for k <= n <= 10000 (numpy's Floyd branch, then its shuffle of the
  /// k picks): k bounded 32-bit draws for the picks and k - 1 for the shuffle, plus any rejections.
  std::vector<std::int64_t> ChoiceWithoutReplacement(std::int64_t n, std::int64_t k);

  /// The complete generator state as 6 words (for checkpoints); SetState(GetState()) continues the same stream.
  [[nodiscard]] std::array<std::uint64_t, 6> GetState() const;
  void SetState(const std::array<std::uint64_t, 6>& s);

 private:
  Uint128 state_ = 0;
  Uint128 inc_ = 0;
  bool has_uint32_ = false;
  std::uint32_t uinteger_ = 0;
};

/// Derives an independent 64-bit seed from a base seed and a stream index (SplitMix64 of both).
[[nodiscard]] std::uint64_t DeriveSeed(std::uint64_t base, std::uint64_t stream);

}  // namespace sratrl
