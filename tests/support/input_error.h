// The message of the InputError a call throws, for tests of error messages ("(no error)" if it throws none).
#pragma once

#include <string>

#include "sratrl/core/check.h"

namespace sratrl::testing {

template <typename F>
std::string InputErrorOf(F&& call) {
  try {
    call();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace sratrl::testing
