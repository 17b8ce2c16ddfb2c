// The TOML env config (ParseEnvConfig) and, on a parsed config, the environment it builds for a few steps.
#include "harness.h"
#include "sratrl/env/config.h"
#include "sratrl/env/highway_env.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  sratrl::fuzz::ExpectParsedOrInputError([&] {
    const sratrl::env::EnvConfig c = sratrl::env::ParseEnvConfig(sratrl::fuzz::Text(data, size), "fuzz.toml");
    if (c.vehicles_count > 200 || c.duration > 60 || c.simulation_frequency > 60) return;  // keep each input fast
    sratrl::env::HighwayEnv env(c, 1);
    sratrl::env::StepResult r;
    std::vector<float> obs = env.Reset(std::uint64_t{1});
    for (int k = 0; k < 3 && !r.terminated && !r.truncated; ++k) obs = env.Step(k % 5, &r);
  });
  return 0;
}
