// Raw NGSIM columns (ParseNgsimRaw), with and without smoothing.
#include "harness.h"
#include "sratrl/ngsim/raw.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  for (const bool smooth : {false, true}) {
    sratrl::ngsim::RawOptions o;
    o.smooth = smooth;
    sratrl::fuzz::ExpectParsedOrInputError(
        [&] { (void)sratrl::ngsim::ParseNgsimRaw(sratrl::fuzz::Text(data, size), "fuzz.csv", o); });
  }
  return 0;
}
