#include "sratrl/core/rng.h"

#include <gtest/gtest.h>

#include "../../support/test_data.h"

namespace sratrl {
namespace {

TEST(SeedSequenceTest, GenerateStateMatchesNumpy) {
  for (const auto& c : testing::Units()["rng"]["cases"]) {
    const auto state = SeedSequence(c["seed"].get<std::uint64_t>()).GenerateState4();
    const auto expected = c["seedsequence_generate_state_uint64_4"].get<std::vector<std::uint64_t>>();
    for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(state[i], expected[i]) << "seed " << c["seed"] << " word " << i;
  }
}

TEST(Pcg64Test, DrawSequenceMatchesNumpyGenerator) {
  for (const auto& c : testing::Units()["rng"]["cases"]) {
    Pcg64 rng(c["seed"].get<std::uint64_t>());
    for (const auto& step : c["sequence"]) {
      const std::string call = step[0];
      if (call.rfind("integers(0,", 0) == 0) {
        const int n = std::stoi(call.substr(11));
        EXPECT_EQ(rng.Integers(n), step[1].get<std::int64_t>()) << call;
      } else if (call == "random()") {
        EXPECT_EQ(rng.NextDouble(), step[1].get<double>()) << call;
      } else {
        const auto open = call.find('('), comma = call.find(','), close = call.find(')');
        const double lo = std::stod(call.substr(open + 1, comma - open - 1));
        const double hi = std::stod(call.substr(comma + 1, close - comma - 1));
        EXPECT_EQ(rng.Uniform(lo, hi), step[1].get<double>()) << call;
      }
    }
  }
}

TEST(Pcg64Test, IntegersOfOneDrawsNothing) {
  Pcg64 a(7), b(7);
  EXPECT_EQ(a.Integers(1), 0);
  EXPECT_EQ(a.NextUint64(), b.NextUint64());
}

TEST(Pcg64Test, IntegersStayInRangeAndCoverIt) {
  Pcg64 rng(3);
  std::vector<int> counts(5, 0);
  for (int i = 0; i < 5000; ++i) {
    const auto v = rng.Integers(5);
    ASSERT_GE(v, 0);
    ASSERT_LT(v, 5);
    ++counts[static_cast<std::size_t>(v)];
  }
  for (int c : counts) EXPECT_GT(c, 800);
}

TEST(DeriveSeedTest, StreamsDiffer) {
  EXPECT_NE(DeriveSeed(1, 0), DeriveSeed(1, 1));
  EXPECT_NE(DeriveSeed(1, 0), DeriveSeed(2, 0));
  EXPECT_EQ(DeriveSeed(5, 9), DeriveSeed(5, 9));
}

}  // namespace
}  // namespace sratrl
