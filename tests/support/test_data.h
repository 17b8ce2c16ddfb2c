// Access to the shared reference data (../shared relative to the project root, where tests run) and one place for
// tolerances.
#pragma once

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "sratrl/core/atomic_file.h"

namespace sratrl::testing {

/// highway-env parity tolerance (issue #2): every compared value within 1e-9 absolute.
inline constexpr double kParityTol = 1e-9;

inline std::string SharedPath(const std::string& rel) { return std::string(SRATRL_SHARED_DIR) + "/" + rel; }

inline nlohmann::json LoadSharedJson(const std::string& rel) {
  return nlohmann::json::parse(ReadFile(SharedPath(rel)));
}

/// units.json of the reference folder.
inline const nlohmann::json& Units() {
  static const nlohmann::json units = LoadSharedJson("reference/highway/units.json");
  return units;
}

}  // namespace sratrl::testing
