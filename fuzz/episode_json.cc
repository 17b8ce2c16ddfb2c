// The episode JSON that `render`, `view` and `snapshots` read.
#include "harness.h"
#include "sratrl/env/episode_json.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  sratrl::fuzz::ExpectParsedOrInputError(
      [&] { (void)sratrl::env::ParseEpisodeJson(sratrl::fuzz::Text(data, size), "fuzz.json"); });
  return 0;
}
