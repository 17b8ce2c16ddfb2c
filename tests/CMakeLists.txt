set(SRATRL_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "the read-only shared folder (reference data)")

sratrl_add_test(core_unit_test SOURCES unit/core/rng_test.cc unit/core/stats_test.cc unit/core/methods_test.cc
  unit/core/atomic_file_test.cc unit/core/rng_numpy_test.cc LIBS sratrl::core nlohmann_json::nlohmann_json)
# The numpy oracle: Debian's interpreter, whose numpy is the one highway-env's references were recorded with.
target_compile_definitions(core_unit_test PRIVATE SRATRL_ORACLE_PYTHON="/usr/bin/python3"
                           SRATRL_ORACLE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/oracle")
sratrl_add_test(sim_unit_test
  SOURCES unit/sim/idm_test.cc unit/sim/bicycle_test.cc unit/sim/mobil_test.cc unit/sim/collision_test.cc
    unit/sim/math_kernels_test.cc
  LIBS sratrl::sim nlohmann_json::nlohmann_json)
sratrl_add_test(env_unit_test
  SOURCES unit/env/reward_test.cc unit/env/config_test.cc unit/env/scenario_test.cc unit/env/task_feasibility_test.cc
    unit/env/replay_test.cc unit/env/parallel_chunks_test.cc
  LIBS sratrl::env TBB::tbb nlohmann_json::nlohmann_json)
sratrl_add_test(ngsim_test SOURCES unit/ngsim/commonroad_test.cc unit/ngsim/raw_test.cc unit/ngsim/replay_scene_test.cc LIBS sratrl::ngsim fmt::fmt)
sratrl_add_test(viz_test SOURCES unit/viz/render_test.cc LIBS sratrl::viz)
sratrl_add_test(reference_test SOURCES reference/highway_env_reference_test.cc
  LIBS sratrl::env nlohmann_json::nlohmann_json)
sratrl_add_test(family_reference_test SOURCES reference/family_road_test.cc LIBS sratrl::env nlohmann_json::nlohmann_json)
sratrl_add_test(conformance_test SOURCES conformance/scenario_conformance_test.cc LIBS sratrl::env)
sratrl_add_test(determinism_test SOURCES determinism/determinism_test.cc LIBS sratrl::env)

add_subdirectory(cli)

sratrl_add_test(experiments_test SOURCES experiments/experiments_test.cc
  LIBS sratrl::experiments nlohmann_json::nlohmann_json fmt::fmt LABELS experiments)
if(SRATRL_WITH_TORCH)
  # A real smoke reproduction (teacher, SRATRL, SAC-Lag, evaluations, report), then its tables checked against the
  # per-run files.
  set(SMOKE_DIR ${CMAKE_CURRENT_BINARY_DIR}/smoke_reproduction)
  add_test(NAME cli_reproduce_smoke COMMAND bash -c "rm -rf '${SMOKE_DIR}' && exec '${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.sh' 0 'report: .*report.md' '$<TARGET_FILE:sratrl>' reproduce --budget smoke --out '${SMOKE_DIR}'")
  set_tests_properties(cli_reproduce_smoke PROPERTIES LABELS "cli;experiments" FIXTURES_SETUP smoke_reproduction)
  add_test(NAME experiments_smoke_report COMMAND experiments_test --gtest_filter=SmokeReportTest.*)
  set_tests_properties(experiments_smoke_report PROPERTIES LABELS experiments ENVIRONMENT SRATRL_SMOKE_DIR=${SMOKE_DIR}
                       FIXTURES_REQUIRED smoke_reproduction)
  # The same reproduction SIGKILLed five times and rerun ends with the same tables and report.
  add_test(NAME cli_reproduce_killed_and_rerun COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.sh 0
           "tables, curves and report equal" ${CMAKE_CURRENT_SOURCE_DIR}/cli/reproduce_kill_rerun.sh
           $<TARGET_FILE:sratrl> ${SMOKE_DIR})
  set_tests_properties(cli_reproduce_killed_and_rerun PROPERTIES LABELS "cli;experiments"
                       FIXTURES_REQUIRED smoke_reproduction)
  # A real single-node Slurm cluster runs the emitted submit.sh of the same reproduction.
  add_test(NAME cli_reproduce_on_slurm COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.sh 0
           "tables, curves and report equal" ${CMAKE_CURRENT_SOURCE_DIR}/cli/slurm_run.sh
           $<TARGET_FILE:sratrl> ${SMOKE_DIR})
  set_tests_properties(cli_reproduce_on_slurm PROPERTIES LABELS "cli;experiments;slurm"
                       FIXTURES_REQUIRED smoke_reproduction)
  sratrl_add_test(rl_sac_lag_test SOURCES rl/sac_lag_test.cc LIBS sratrl::rl LABELS learning)
  sratrl_add_test(rl_networks_test SOURCES rl/networks_test.cc LIBS sratrl::rl LABELS learning)
  sratrl_add_test(rl_native_mlp_test SOURCES rl/native_mlp_test.cc LIBS sratrl::rl LABELS learning)
  sratrl_add_test(rl_sac_lag_native_test SOURCES rl/sac_lag_native_test.cc LIBS sratrl::rl LABELS learning)
  sratrl_add_test(rl_flat_params_test SOURCES rl/flat_params_test.cc LIBS sratrl::rl LABELS learning)
  sratrl_add_test(rl_trainer_test SOURCES rl/trainer_test.cc LIBS sratrl::rl LABELS learning)
  sratrl_add_test(rl_ppo_lag_test SOURCES rl/ppo_lag_test.cc LIBS sratrl::rl LABELS learning)
  sratrl_add_test(rl_guidance_test SOURCES rl/guidance_test.cc LIBS sratrl::rl LABELS learning)
  sratrl_add_test(rl_lagrange_test SOURCES rl/lagrange_test.cc LIBS sratrl::rl LABELS learning)
  sratrl_add_test(rl_teacher_methods_test SOURCES rl/teacher_methods_test.cc
    LIBS sratrl::rl nlohmann_json::nlohmann_json LABELS learning)
  sratrl_add_test(rl_bound_test SOURCES rl/bound_test.cc LIBS sratrl::rl LABELS learning)
  sratrl_add_test(rl_method_recipe_test SOURCES rl/method_recipe_test.cc LIBS sratrl::rl LABELS learning)
  sratrl_add_test(rl_archive_check_test SOURCES rl/archive_check_test.cc LIBS sratrl::rl LABELS learning)
  # Real processes SIGKILLed and resumed: the CLI is the process under test.
  sratrl_add_test(rl_kill_resume_test SOURCES rl/kill_resume_test.cc LIBS sratrl::rl LABELS learning)
  target_compile_definitions(rl_kill_resume_test PRIVATE SRATRL_CLI="$<TARGET_FILE:sratrl>")
  add_dependencies(rl_kill_resume_test sratrl)
endif()
