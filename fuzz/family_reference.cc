// The highway-env family's reference files (schema family-1) of `compare-highway-env`, replayed from their recorded
// state and from the seed.
#include "harness.h"
#include "sratrl/env/family/family_reference.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  for (const bool from_seed : {false, true}) {
    sratrl::fuzz::ExpectParsedOrInputError(
        [&] { (void)sratrl::env::family::CompareFamilyCase(sratrl::fuzz::Text(data, size), from_seed); });
  }
  return 0;
}
