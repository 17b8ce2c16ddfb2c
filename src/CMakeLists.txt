# core <- sim <- (ngsim) <- env <- rl: only rl links LibTorch.
add_library(sratrl_core core/rng.cc core/atomic_file.cc core/runtime.cc core/stats.cc core/config_text.cc core/methods.cc)
add_library(sratrl::core ALIAS sratrl_core)
target_include_directories(sratrl_core PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_compile_definitions(sratrl_core PUBLIC SRATRL_VERSION="${PROJECT_VERSION}")
sratrl_target_options(sratrl_core)
target_link_libraries(sratrl_core PUBLIC nlohmann_json::nlohmann_json PRIVATE fmt::fmt)

add_library(sratrl_sim
  sim/numeric.cc sim/road.cc sim/traffic.cc sim/collision.cc sim/world.cc sim/spawn.cc
  sim/math_kernels.cc sim/math_kernels_avx2.cc sim/math_kernels_avx512.cc
  sim/net/lane.cc sim/net/road_network.cc sim/net/net_world.cc)
add_library(sratrl::sim ALIAS sratrl_sim)
target_link_libraries(sratrl_sim PUBLIC sratrl_core PRIVATE PkgConfig::SLEEF)
sratrl_target_options(sratrl_sim)
# Only the SIMD kernels are built for AVX2 / AVX-512; they are called after a run-time CPU check.
set_source_files_properties(sim/math_kernels_avx2.cc PROPERTIES COMPILE_OPTIONS "-mavx2")
set_source_files_properties(sim/math_kernels_avx512.cc PROPERTIES COMPILE_OPTIONS "-mavx2;-mavx512f")

# ngsim: recorded US-101 traffic (CommonRoad XML via pugixml, raw NGSIM columns), its straight-road replay scene
# and the car-following check on the simulator's IDM; below env, which replays it.
add_library(sratrl_ngsim ngsim/commonroad.cc ngsim/raw.cc ngsim/car_following.cc ngsim/replay_scene.cc)
add_library(sratrl::ngsim ALIAS sratrl_ngsim)
target_link_libraries(sratrl_ngsim PUBLIC sratrl_sim PRIVATE pugixml::pugixml fmt::fmt)
sratrl_target_options(sratrl_ngsim)

add_library(sratrl_env env/config.cc env/registry.cc env/highway_env.cc env/batched_env.cc env/episode_json.cc
  env/scripted_policy.cc env/replay.cc env/task_measure.cc env/parallel_chunks.cc
  env/family/roads.cc env/family/family_config.cc env/family/family_env.cc env/family/family_reference.cc)
add_library(sratrl::env ALIAS sratrl_env)
target_link_libraries(sratrl_env PUBLIC sratrl_sim sratrl_ngsim PRIVATE fmt::fmt PkgConfig::TOMLPP TBB::tbb
  nlohmann_json::nlohmann_json)
sratrl_target_options(sratrl_env)

# viz: scenes drawn with cairo (render(), episode videos, the report's snapshots); below rl, no LibTorch.
add_library(sratrl_viz viz/render.cc)
add_library(sratrl::viz ALIAS sratrl_viz)
target_link_libraries(sratrl_viz PUBLIC sratrl_env PRIVATE PkgConfig::CAIRO fmt::fmt)
sratrl_target_options(sratrl_viz)

# experiments: the paper's programme as jobs, and the report; reads run files only (no LibTorch); viz draws the
# report's snapshots.
add_library(sratrl_experiments experiments/plan.cc experiments/report.cc experiments/run_csv.cc)
add_library(sratrl::experiments ALIAS sratrl_experiments)
target_link_libraries(sratrl_experiments PUBLIC sratrl_core PRIVATE sratrl_viz fmt::fmt nlohmann_json::nlohmann_json)
sratrl_target_options(sratrl_experiments)
# GCC 12 reports false -Wrestrict positives on std::string concatenation (GCC bug 105329).
target_compile_options(sratrl_experiments PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)

# rl: the only layer that links LibTorch.
if(SRATRL_WITH_TORCH)
  add_library(sratrl_rl rl/networks.cc rl/flat_params.cc rl/replay_buffer.cc rl/sac_lag.cc rl/sac_lag_native.cc rl/guidance.cc rl/trainer.cc rl/ppo_lag.cc
    rl/policy_io.cc rl/lagrange.cc rl/archive_check.cc rl/bound.cc
    rl/checkpoint_io.cc rl/run_files.cc rl/methods/method.cc rl/methods/registry.cc rl/methods/sac_lag_method.cc rl/methods/sratrl_method.cc
    rl/methods/egpo_method.cc rl/methods/ft_method.cc)
  add_library(sratrl::rl ALIAS sratrl_rl)
  # The native engine's networks on oneDNN primitives: torch-free, so none of its TUs pays LibTorch's headers.
  add_library(sratrl_native rl/native/native_mlp.cc)
  add_library(sratrl::native ALIAS sratrl_native)
  target_include_directories(sratrl_native PUBLIC ${PROJECT_SOURCE_DIR}/include)
  target_link_libraries(sratrl_native PRIVATE DNNL::dnnl)
  sratrl_target_options(sratrl_native)
  target_link_libraries(sratrl_rl PUBLIC sratrl_env sratrl_native torch PRIVATE fmt::fmt nlohmann_json::nlohmann_json PkgConfig::MINIZIP ZLIB::ZLIB)
  sratrl_target_options(sratrl_rl)
  # Each LibTorch translation unit costs ~18 s and 1.1 GB to compile; a precompiled header halves that.
  target_precompile_headers(sratrl_rl PRIVATE <torch/torch.h>)
endif()
