// Episode recordings and highway-env reference cases as JSON.
#pragma once

#include <string>
#include <vector>

#include "sratrl/env/highway_env.h"

namespace sratrl::env {

/// Records every vehicle at every policy step of one episode, for viewers and later checks.
class EpisodeRecorder {
 public:
  explicit EpisodeRecorder(const HighwayEnv& env);
  /// Call after Reset (action -1) and after every Step; `driver` ("student"/"teacher", empty: not recorded) says
  /// who chose the action.
  void Record(const HighwayEnv& env, int action, const StepResult* result, const std::string& driver = "");
  /// The JSON document (schema in docs/cli.md).
  [[nodiscard]] std::string Dump() const;

 private:
  std::string config_toml_;
  std::vector<std::string> steps_;  // one serialized JSON object per step
};

/// One recorded step, as read back.
struct RecordedStep {
  int t = 0;
  double time = 0;
  int action = -1;  // -1: the reset
  double reward = 0, cost = 0;
  bool terminated = false, truncated = false;
  std::string driver;
  struct Vehicle {
    double x, y, heading, speed;
    int lane, target_lane;
    bool crashed;
  };
  std::vector<Vehicle> vehicles;  // [0] is the ego
};

struct RecordedEpisode {
  EnvConfig config;
  std::vector<RecordedStep> steps;
};

/// Reads an episode written by EpisodeRecorder (schema_version 1). Malformed input throws InputError naming
/// `source`, the step and the key.
[[nodiscard]] RecordedEpisode ParseEpisodeJson(const std::string& json_text, const std::string& source);

/// Largest absolute difference of one recorded field.
struct FieldDiff {
  std::string field;
  double max_abs_diff = 0;
  int count = 0;      // values compared
  std::string where;  // location of the largest difference (step/frame and vehicle or index)
};

/// Result of replaying one highway-env reference case.
struct CaseComparison {
  std::string mode;  // "initial" (from the recorded vehicles) or "seed" (from reset(seed))
  std::vector<FieldDiff> fields;
  double max_abs_diff = 0;
};

/// Replays a reference case (the schema of shared/reference/highway/README.md). `math` is "exact" or "simd".
/// Throws InputError for malformed or unsupported files.
[[nodiscard]] CaseComparison CompareHighwayEnvCase(const std::string& json_text, bool from_seed,
                                                   const std::string& math);

}  // namespace sratrl::env
