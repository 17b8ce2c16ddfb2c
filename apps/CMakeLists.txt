add_executable(sratrl sratrl/main.cc sratrl/cmd_rollout.cc sratrl/cmd_compare.cc sratrl/cmd_bench.cc
               sratrl/cmd_scenario.cc sratrl/cmd_reproduce.cc sratrl/cmd_render.cc)
target_link_libraries(sratrl PRIVATE sratrl::env sratrl::viz sratrl::experiments fmt::fmt CLI11::CLI11 nlohmann_json::nlohmann_json)
# `reproduce` and `report` run scripts/figures.py from the source tree.
target_compile_definitions(sratrl PRIVATE SRATRL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
sratrl_target_options(sratrl)
# GCC 12 reports false -Wrestrict positives on std::string concatenation (GCC bug 105329).
target_compile_options(sratrl PRIVATE -Wno-restrict)
if(SRATRL_WITH_TORCH)
  target_sources(sratrl PRIVATE sratrl/cmd_bench_sac.cc sratrl/cmd_train.cc sratrl/cmd_eval.cc)
  target_link_libraries(sratrl PRIVATE sratrl::rl)
  target_compile_definitions(sratrl PRIVATE SRATRL_WITH_TORCH)
endif()
