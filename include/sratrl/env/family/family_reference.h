// The reader and comparator of highway-env's family reference episodes (schema `family-1`,
// shared/reference/family/README.md): a file is replayed from its recorded initial state and from its seed alone,
// and every vehicle (by uid), frame, observation, reward, reward term, flag and the generator's state after each
// step is compared. The file is outside input: every malformed part is an InputError naming it.
#pragma once

#include <string>

#include "sratrl/env/episode_json.h"

namespace sratrl::env::family {

/// Whether a parsed reference file is a family-1 file (else it is highway-v0's schema).
[[nodiscard]] bool IsFamilyReference(const std::string& json_text);

/// Replays a family-1 file; `from_seed` false starts from its recorded initial vehicles and generator state.
[[nodiscard]] CaseComparison CompareFamilyCase(const std::string& json_text, bool from_seed);

}  // namespace sratrl::env::family
