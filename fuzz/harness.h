// Shared contract of the fuzz harnesses: a parser of outside input either returns or throws InputError (the one
// clear message users see); any other exception, a crash, a sanitizer report, a leak or a hang is a finding.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "sratrl/core/check.h"

namespace sratrl::fuzz {

inline std::string Text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

/// Runs `parse`, accepting InputError only.
template <typename Fn>
void ExpectParsedOrInputError(Fn&& parse) {
  try {
    parse();
  } catch (const InputError&) {
  }
}

}  // namespace sratrl::fuzz
