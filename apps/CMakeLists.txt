add_executable(sratrl sratrl/main.cc sratrl/cmd_rollout.cc sratrl/cmd_compare.cc sratrl/cmd_bench.cc
               sratrl/cmd_scenario.cc)
target_link_libraries(sratrl PRIVATE sratrl::env fmt::fmt CLI11::CLI11 nlohmann_json::nlohmann_json)
sratrl_target_options(sratrl)
