// Raw NGSIM columns (ParseNgsimRaw), with and without smoothing; then the raw replay with the first ego candidate.
#include <memory>

#include "harness.h"
#include "sratrl/env/highway_env.h"
#include "sratrl/env/registry.h"
#include "sratrl/ngsim/raw.h"
#include "sratrl/ngsim/replay_scene.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  for (const bool smooth : {false, true}) {
    sratrl::ngsim::RawOptions o;
    o.smooth = smooth;
    sratrl::fuzz::ExpectParsedOrInputError([&] {
      const auto raw = sratrl::ngsim::ParseNgsimRaw(sratrl::fuzz::Text(data, size), "fuzz.csv", o);
      sratrl::ngsim::RawReplayOptions w;
      w.duration = 2;
      const auto egos = sratrl::ngsim::RawEgoCandidates(raw, w);
      if (egos.empty()) return;
      auto scene = std::make_shared<sratrl::ngsim::ReplayScene>(
          sratrl::ngsim::BuildRawReplayScene(raw, egos.front(), "fuzz", w));
      sratrl::env::HighwayEnv env(sratrl::env::ScenarioDefaults("lanechange"), scene, {});
      sratrl::env::StepResult r;
      std::vector<float> obs = env.Reset(std::uint64_t{0});
      for (int k = 0; k < 2 && !r.terminated && !r.truncated; ++k) obs = env.Step(1, &r);
    });
  }
  return 0;
}
