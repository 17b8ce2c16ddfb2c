// Errors for bad input: one exception type whose message names the problem (the CLI prints it and exits 2).
#pragma once

#include <stdexcept>
#include <string>

namespace sratrl {

/// A user-facing error: bad config value, malformed file, unknown name.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A training run whose numbers stopped being finite (NaN/inf in a loss, a parameter or a multiplier): the message
/// names the quantity and the epoch; the CLI prints it and exits 4, and the run's last good checkpoint stays.
class DivergedError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace sratrl

/// Invariant check that stays on in release builds.
#define SRATRL_CHECK(cond, msg)                                                                \
  do {                                                                                         \
    if (!(cond)) throw std::logic_error(std::string("check failed: ") + #cond + ": " + (msg)); \
  } while (0)
