// Typed reads of parsed JSON (nlohmann) for every reader of outside JSON files, as InputError on bad input.
#pragma once

#include <fmt/format.h>

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <type_traits>
#include <utility>

#include "sratrl/core/check.h"

namespace sratrl {

/// A JSON value as T; `what` names it in the error. An integer type takes only a JSON integer within its range:
/// nlohmann's get<int> casts a float such as 1e30 to int unchecked (undefined behaviour; UBSan: "outside the range
/// of representable values").
template <typename T>
T JsonAs(const nlohmann::json& v, const std::string& what) {
  if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
    const bool in_range = v.is_number_unsigned()  ? std::in_range<T>(v.get<std::uint64_t>())
                          : v.is_number_integer() ? std::in_range<T>(v.get<std::int64_t>())
                                                  : false;
    if (!in_range) throw InputError(fmt::format("{} is {}, not an integer in range", what, v.dump()));
    return v.is_number_unsigned() ? static_cast<T>(v.get<std::uint64_t>()) : static_cast<T>(v.get<std::int64_t>());
  } else {
    try {
      return v.get<T>();
    } catch (const nlohmann::json::exception& e) {
      throw InputError(fmt::format("{} has the wrong type ({})", what, e.what()));
    }
  }
}

}  // namespace sratrl
