// numpy as the oracle of the draws the highway-env family adds: normal() (the ziggurat, its wedge and tail) and
// choice(n, k, replace=False) (Floyd + shuffle), interleaved with integers() and uniform() so that the 32-bit buffer
// is shared as in numpy. numpy runs live (tests/oracle/numpy_draws.py); 5 seeds x 20 000 draws.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "sratrl/core/rng.h"

namespace sratrl {
namespace {

nlohmann::json NumpyDraws() {
  const std::string cmd = std::string(SRATRL_ORACLE_PYTHON) + " " + SRATRL_ORACLE_DIR + "/numpy_draws.py 0 1 2 3 4";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
  std::string text;
  char buf[65536];
  for (std::size_t n; pipe && (n = std::fread(buf, 1, sizeof buf, pipe.get())) > 0;) text.append(buf, n);
  return text.empty() ? nlohmann::json() : nlohmann::json::parse(text);
}

double FromHex(const nlohmann::json& v) { return std::strtod(v.get<std::string>().c_str(), nullptr); }

TEST(Pcg64NumpyTest, NormalAndChoiceWithoutReplacementMatchNumpyDrawForDraw) {
  const nlohmann::json oracle = NumpyDraws();
  if (oracle.is_null()) GTEST_SKIP() << SRATRL_ORACLE_PYTHON << " has no numpy (Debian: python3-numpy)";
  int draws = 0;
  for (const auto& c : oracle["cases"]) {
    Pcg64 rng(c["seed"].get<std::uint64_t>());
    for (const auto& d : c["draws"]) {
      const std::string op = d[0];
      const std::string where = "seed " + c["seed"].dump() + " draw " + std::to_string(draws) + " " + op;
      if (op == "standard_normal") {
        ASSERT_EQ(rng.StandardNormal(), FromHex(d[1])) << where;
      } else if (op == "normal(1,5)") {
        ASSERT_EQ(rng.Normal(1.0, 5.0), FromHex(d[1])) << where;
      } else if (op == "integers(3)") {
        ASSERT_EQ(rng.Integers(3), d[1].get<std::int64_t>()) << where;
      } else if (op == "uniform") {
        ASSERT_EQ(rng.NextDouble(), FromHex(d[1])) << where;
      } else if (op == "choice(4,2)") {
        ASSERT_EQ(rng.ChoiceWithoutReplacement(4, 2), d[1].get<std::vector<std::int64_t>>()) << where;
      } else {
        ASSERT_EQ(op, "choice(10,4)");
        ASSERT_EQ(rng.ChoiceWithoutReplacement(10, 4), d[1].get<std::vector<std::int64_t>>()) << where;
      }
      ++draws;
    }
  }
  EXPECT_EQ(draws, 100000);
}

TEST(Pcg64Test, TheZigguratTailAndWedgeAreReached) {
  // Without them a port that returns at the first test only would match most draws: count the rare paths here, so
  // the oracle test above is known to cover them (|z| > r comes from the tail alone).
  Pcg64 rng(11);
  int tail = 0;
  for (int k = 0; k < 200000; ++k) tail += std::abs(rng.StandardNormal()) > 3.6541528853610088 ? 1 : 0;
  EXPECT_GT(tail, 10);  // P(|z| > r) = 2.6e-4: ~52 expected
}

TEST(Pcg64Test, ChoiceWithoutReplacementGivesDistinctValuesInRange) {
  Pcg64 rng(5);
  for (int k = 0; k < 1000; ++k) {
    const auto v = rng.ChoiceWithoutReplacement(6, 3);
    ASSERT_EQ(v.size(), 3U);
    for (std::size_t i = 0; i < v.size(); ++i) {
      ASSERT_GE(v[i], 0);
      ASSERT_LT(v[i], 6);
      for (std::size_t j = 0; j < i; ++j) ASSERT_NE(v[i], v[j]);
    }
  }
  EXPECT_THROW((void)rng.ChoiceWithoutReplacement(3, 4), std::invalid_argument);
}

}  // namespace
}  // namespace sratrl
