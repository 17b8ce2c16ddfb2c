// Acceptance against the real highway-env (shared/reference/highway): every recorded vehicle field, observation,
// reward and flag, at every step and recorded frame, from the recorded initial state and from the seed alone.
#include <gtest/gtest.h>

#include "../support/test_data.h"
#include "sratrl/core/check.h"
#include "sratrl/env/episode_json.h"

namespace sratrl::env {
namespace {

struct CaseParam {
  std::string file;
  std::string math;
};

std::vector<CaseParam> Cases() {
  std::vector<CaseParam> cases;
  for (const auto& entry : testing::LoadSharedJson("reference/highway/index.json")) {
    for (const std::string math : {"exact", "simd"}) cases.push_back({entry["file"].get<std::string>(), math});
  }
  return cases;
}

class HighwayEnvReference : public ::testing::TestWithParam<CaseParam> {};

TEST_P(HighwayEnvReference, MatchesFromInitialStateAndFromSeed) {
  const std::string text = ReadFile(testing::SharedPath("reference/highway/" + GetParam().file));
  for (const bool from_seed : {false, true}) {
    const CaseComparison c = CompareHighwayEnvCase(text, from_seed, GetParam().math);
    EXPECT_GT(c.fields.size(), 20u);
    for (const auto& f : c.fields) {
      EXPECT_GT(f.count, 0) << f.field;
      EXPECT_LE(f.max_abs_diff, testing::kParityTol) << c.mode << " " << f.field << " at " << f.where;
    }
  }
}

TEST(HighwayEnvReference, ExactMathIsBitIdentical) {
  for (const auto& p : Cases()) {
    if (p.math != "exact") continue;
    const std::string text = ReadFile(testing::SharedPath("reference/highway/" + p.file));
    EXPECT_EQ(CompareHighwayEnvCase(text, true, "exact").max_abs_diff, 0.0) << p.file;
  }
}

TEST(HighwayEnvReference, MalformedCaseIsAnInputError) {
  EXPECT_THROW((void)CompareHighwayEnvCase("{", false, "exact"), InputError);
  EXPECT_THROW((void)CompareHighwayEnvCase("{\"env_id\": \"merge-v0\"}", false, "exact"), InputError);
}

INSTANTIATE_TEST_SUITE_P(Cases, HighwayEnvReference, ::testing::ValuesIn(Cases()), [](const auto& param_info) {
  std::string n = param_info.param.file.substr(0, param_info.param.file.size() - 5) + "_" + param_info.param.math;
  for (char& ch : n) {
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  }
  return n;
});

}  // namespace
}  // namespace sratrl::env
