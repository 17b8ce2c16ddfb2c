// Confidence intervals against published values (scipy.stats.t.ppf(0.975, dof); Wilson intervals as in
// statsmodels.stats.proportion.proportion_confint(method="wilson")).
#include "sratrl/core/stats.h"

#include <gtest/gtest.h>

#include <cmath>

namespace sratrl {
namespace {

TEST(StatsTest, StudentQuantilesMatchTheTables) {
  EXPECT_DOUBLE_EQ(StudentT95(1), 12.706);
  EXPECT_DOUBLE_EQ(StudentT95(2), 4.303);
  EXPECT_DOUBLE_EQ(StudentT95(47), 2.000);  // 2.012 exactly; the 60-dof row (conservative to 0.6 %)
  EXPECT_DOUBLE_EQ(StudentT95(100000), 1.960);
}

TEST(StatsTest, MeanIntervalUsesTheSampleStandardDeviation) {
  const Interval r = MeanInterval({1, 2, 3});  // s = 1: 2 +- 4.303 / sqrt(3)
  EXPECT_DOUBLE_EQ(r.mean, 2);
  EXPECT_NEAR(r.hi - r.mean, 4.303 / std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(r.mean - r.lo, 4.303 / std::sqrt(3.0), 1e-12);
  const Interval one = MeanInterval({5});
  EXPECT_EQ(one.lo, 5);
  EXPECT_EQ(one.hi, 5);
}

TEST(StatsTest, WilsonIntervalMatchesPublishedValues) {
  const Interval half = WilsonInterval(5, 10);
  EXPECT_NEAR(half.lo, 0.2366, 1e-4);
  EXPECT_NEAR(half.hi, 0.7634, 1e-4);
  const Interval none = WilsonInterval(0, 48);  // no crash in 48 episodes still allows up to 7.4 %
  EXPECT_NEAR(none.lo, 0.0, 1e-12);
  EXPECT_NEAR(none.hi, 3.8416 / (48 + 3.8416), 1e-9);
}

}  // namespace
}  // namespace sratrl
