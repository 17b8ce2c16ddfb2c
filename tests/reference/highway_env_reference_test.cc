// Acceptance against the real highway-env (shared/reference/highway): every recorded vehicle field, observation,
// reward and flag, at every step and recorded frame, from the recorded initial state and from the seed alone.
#include <gtest/gtest.h>

#include <functional>

#include "../support/input_error.h"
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

// Issue #15's findings: a case whose config bypasses the TOML parser (lanes_count 0 segfaulted; 1e9 / -5 cars
// ended in bad_alloc / vector::reserve) or that holds nothing to compare (it printed max_abs_diff=0) is an
// InputError naming the problem.
TEST(HighwayEnvReference, ImpossibleConfigsAndEmptyCasesAreInputErrorsNamingTheProblem) {
  const nlohmann::json good = testing::LoadSharedJson("reference/highway/case_aggr_d1.5_s0.json");
  auto error_of = [&](const std::function<void(nlohmann::json&)>& edit) {
    nlohmann::json doc = good;
    edit(doc);
    return testing::InputErrorOf([&] { (void)CompareHighwayEnvCase(doc.dump(), false, "exact"); });
  };
  EXPECT_EQ(error_of([](auto& d) { d["config"]["lanes_count"] = 0; }), "config: 'lanes' = 0 is out of range [1, 16]");
  EXPECT_EQ(error_of([](auto& d) { d["config"]["vehicles_count"] = 1000000000; }),
            "config: 'vehicles_count' = 1000000000 is out of range [0, 1000]");
  EXPECT_EQ(error_of([](auto& d) { d["config"]["vehicles_count"] = -5; }),
            "config: 'vehicles_count' = -5 is out of range [0, 1000]");
  EXPECT_EQ(error_of([](auto& d) { d["steps"] = nlohmann::json::array(); }),
            "case: 'steps' holds no policy step after t = 0: nothing to compare");
  EXPECT_EQ(error_of([](auto& d) { d["steps"] = nlohmann::json::array({d["steps"][0]}); }),
            "case: 'steps' holds no policy step after t = 0: nothing to compare");
  EXPECT_EQ(error_of([](auto& d) { d["actions"] = nlohmann::json::array(); }), "case: 'actions' has 0 entries, 'steps' 40 policy steps");
  EXPECT_EQ(error_of([](auto& d) { d["steps"][1]["vehicles"][0][0] = 99; }), "case: vehicle row 0 names vehicle 99 of 21");
  // Found by the reference_json harness (finding 6): a recorded lane index beyond the road read past the lane tables.
  EXPECT_EQ(error_of([](auto& d) { d["initial"]["vehicles"][2]["lane_index"][2] = 4; }),
            "case: initial.vehicles[2].lane_index is lane 4, outside the road's lanes 0..3");
  EXPECT_EQ(error_of([](auto& d) { d["initial"]["vehicles"][0]["target_lane_index"][2] = -1; }),
            "case: initial.vehicles[0].target_lane_index is lane -1, outside the road's lanes 0..3");
  // Found reading finding 6's code: an integer field holding a float beyond int was cast unchecked (UB).
  EXPECT_EQ(error_of([](auto& d) { d["initial"]["vehicles"][1]["lane_index"][2] = 1e30; }),
            "case: initial.vehicles[1].lane_index is 1e+30, not an integer in range");
  EXPECT_EQ(error_of([](auto& d) { d["config"]["lanes_count"] = 4.5; }),
            "case: config 'lanes_count' is 4.5, not an integer in range");
  EXPECT_EQ(error_of([](auto& d) { d["steps"][3]["action"] = 7; }), "case: step 3: action 7 outside [0, 5)");
  // Found by the reference_json harness (finding 7): a recorded observation row longer than the observation's.
  EXPECT_EQ(error_of([](auto& d) { d["initial"]["obs"][0].push_back(0.5); }).substr(0, 54),
            "case: a recorded observation is not 5 rows of 5 values");
  EXPECT_EQ(error_of([](auto&) {}), "(no error)");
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
