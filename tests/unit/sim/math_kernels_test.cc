// The batched math kernels against each other: the AVX-512 free-road form must give the AVX2 form's bits, and the
// SIMD forms must stay within a few ulp of glibc (the exact form).
#include "sratrl/sim/math_kernels.h"
#include "sratrl/sim/math_kernels_isa.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace sratrl::sim {
namespace {

struct FreeRoadInputs {
  std::vector<double> speed, v0, delta;
};

FreeRoadInputs RandomInputs(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  FreeRoadInputs in;
  for (int i = 0; i < n; ++i) {
    in.speed.push_back(i % 17 == 0 ? 0.0 : 40 * u(rng) - 2);  // also standing and reversing cars
    in.v0.push_back(i % 13 == 0 ? 0.0 : 35 * u(rng));         // and a zero target (not_zero's eps)
    in.delta.push_back(3.5 + u(rng));
  }
  return in;
}

TEST(MathKernelsTest, Avx512FreeRoadGivesTheAvx2Bits) {
  if (!Avx512Available()) GTEST_SKIP() << "no AVX-512 on this CPU";
  for (const int n : {1, 7, 8, 13, 51, 200}) {
    const FreeRoadInputs in = RandomInputs(n, static_cast<std::uint64_t>(n));
    std::vector<double> o2(n), l2(n), o5(n), l5(n);
    avx2::FreeRoad(3.0, n, in.speed.data(), in.v0.data(), in.delta.data(), o2.data(), l2.data());
    avx512::FreeRoad(3.0, n, in.speed.data(), in.v0.data(), in.delta.data(), o5.data(), l5.data());
    for (int i = 0; i < n; ++i) {
      ASSERT_EQ(std::bit_cast<std::uint64_t>(o2[i]), std::bit_cast<std::uint64_t>(o5[i])) << n << " " << i;
      ASSERT_EQ(std::bit_cast<std::uint64_t>(l2[i]), std::bit_cast<std::uint64_t>(l5[i])) << n << " " << i;
    }
  }
}

TEST(MathKernelsTest, SimdFreeRoadIsWithinAFewUlpOfGlibc) {
  const int n = 4096;
  const FreeRoadInputs in = RandomInputs(n, 11);
  std::vector<double> exact(n), simd(n), unused(n);
  BatchFreeRoad(true, 3.0, n, in.speed.data(), in.v0.data(), in.delta.data(), exact.data(), unused.data());
  BatchFreeRoad(false, 3.0, n, in.speed.data(), in.v0.data(), in.delta.data(), simd.data(), unused.data());
  for (int i = 0; i < n; ++i) {
    // a (1 - r^delta): the error of r^delta (a few ulp of a value <= ~1e3) bounds the absolute error.
    EXPECT_NEAR(simd[i], exact[i], 1e-12 * std::max(1.0, std::abs(exact[i]))) << i;
  }
}

}  // namespace
}  // namespace sratrl::sim
