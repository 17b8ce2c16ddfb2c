// Bounds on a configuration file's text, checked before any parser sees it: toml++ recurses once per part of a dotted
// key or table header (a 10^5-part key is a stack overflow) and CLI11's reader is quadratic in them. Our configs are
// flat key = value files, so the bounds are far above anything meaningful and far below what hurts.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace sratrl {

inline constexpr std::size_t kMaxConfigBytes = 1 << 20;  // 1 MiB
inline constexpr int kMaxConfigKeyParts = 16;            // parts of one dotted key or table header
inline constexpr int kMaxConfigNesting = 32;             // arrays / inline tables inside one another

/// Throws InputError naming `source`, the line and the bound when `text` exceeds one of the bounds above. Strings
/// (basic, literal, multi-line) and comments are skipped, so their content is never counted.
void CheckConfigText(std::string_view text, const std::string& source);

}  // namespace sratrl
