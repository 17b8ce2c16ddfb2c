// The highway-env reference cases of `compare-highway-env` (replayed from their recorded state and from the seed).
#include "harness.h"
#include "sratrl/env/episode_json.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  for (const bool from_seed : {false, true}) {
    sratrl::fuzz::ExpectParsedOrInputError(
        [&] { (void)sratrl::env::CompareHighwayEnvCase(sratrl::fuzz::Text(data, size), from_seed, "exact"); });
  }
  return 0;
}
