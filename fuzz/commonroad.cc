// CommonRoad XML (ParseCommonRoad), then the straight-road replay scene and two replayed steps.
#include <memory>

#include "harness.h"
#include "sratrl/env/highway_env.h"
#include "sratrl/env/registry.h"
#include "sratrl/ngsim/commonroad.h"
#include "sratrl/ngsim/replay_scene.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  sratrl::fuzz::ExpectParsedOrInputError([&] {
    const auto rec = sratrl::ngsim::ParseCommonRoad(sratrl::fuzz::Text(data, size), "fuzz.xml");
    auto scene = std::make_shared<sratrl::ngsim::ReplayScene>(sratrl::ngsim::BuildReplayScene(rec));
    if (scene->tracks.size() > 300 || scene->lanes > 12) return;
    sratrl::env::HighwayEnv env(sratrl::env::ScenarioDefaults("lanechange"), scene, {});
    sratrl::env::StepResult r;
    std::vector<float> obs = env.Reset(std::uint64_t{0});
    for (int k = 0; k < 2 && !r.terminated && !r.truncated; ++k) obs = env.Step(1, &r);
  });
  return 0;
}
