// `--set key=value` overrides (ApplyOverride), each line of the input one override, then Validate.
#include <sstream>

#include "harness.h"
#include "sratrl/env/config.h"
#include "sratrl/env/registry.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(sratrl::fuzz::Text(data, size));
  sratrl::env::EnvConfig c = sratrl::env::ScenarioDefaults("lanechange");
  for (std::string line; std::getline(in, line);) {
    sratrl::fuzz::ExpectParsedOrInputError([&] { sratrl::env::ApplyOverride(&c, line); });
  }
  sratrl::fuzz::ExpectParsedOrInputError([&] { sratrl::env::Validate(c); });
  return 0;
}
