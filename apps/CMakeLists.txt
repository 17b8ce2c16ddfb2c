add_executable(sratrl sratrl/main.cc sratrl/cmd_rollout.cc sratrl/cmd_compare.cc sratrl/cmd_bench.cc
               sratrl/cmd_scenario.cc)
target_link_libraries(sratrl PRIVATE sratrl::env fmt::fmt CLI11::CLI11 nlohmann_json::nlohmann_json)
sratrl_target_options(sratrl)
if(SRATRL_WITH_TORCH)
  target_sources(sratrl PRIVATE sratrl/cmd_bench_sac.cc sratrl/cmd_train.cc sratrl/cmd_eval.cc)
  target_link_libraries(sratrl PRIVATE sratrl::rl)
  target_compile_definitions(sratrl PRIVATE SRATRL_WITH_TORCH)
endif()
