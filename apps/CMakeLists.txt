add_executable(sratrl sratrl/main.cc sratrl/cmd_rollout.cc sratrl/cmd_calibrate.cc sratrl/cmd_compare.cc sratrl/cmd_bench.cc
               sratrl/cmd_scenario.cc sratrl/cmd_reproduce.cc sratrl/local_runner.cc sratrl/cmd_render.cc
               sratrl/cmd_view.cc)
target_link_libraries(sratrl PRIVATE sratrl::env sratrl::viz sratrl::experiments fmt::fmt CLI11::CLI11 nlohmann_json::nlohmann_json)
# `reproduce` and `report` run scripts/figures.py from the source tree.
target_compile_definitions(sratrl PRIVATE SRATRL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
sratrl_target_options(sratrl)
# `view` compiles the HTML player in, so the binary needs no source tree at run time.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/sratrl/viewer/viewer.html SRATRL_VIEWER_HTML)
configure_file(sratrl/viewer/viewer_html.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/viewer_html.h @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS sratrl/viewer/viewer.html)
target_include_directories(sratrl PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
# GCC 12 reports false -Wrestrict positives on std::string concatenation (GCC bug 105329).
target_compile_options(sratrl PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
if(SRATRL_WITH_TORCH)
  target_sources(sratrl PRIVATE sratrl/cmd_bench_sac.cc sratrl/cmd_train.cc sratrl/cmd_eval.cc sratrl/cmd_bound.cc)
  target_link_libraries(sratrl PRIVATE sratrl::rl)
  target_compile_definitions(sratrl PRIVATE SRATRL_WITH_TORCH)
endif()
