add_executable(sim_bench sim_bench.cc)
target_link_libraries(sim_bench PRIVATE sratrl::env benchmark::benchmark)
sratrl_target_options(sim_bench)
