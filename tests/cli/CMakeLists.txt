# End-to-end checks of the CLI, run the way a user runs it.
set(EXPECT ${CMAKE_CURRENT_SOURCE_DIR}/expect.sh)
set(REF ${SRATRL_SHARED_DIR}/reference/highway)
file(GLOB REF_CASES ${REF}/case_*.json)

function(sratrl_cli_test name rc regex)
  add_test(NAME ${name} COMMAND ${EXPECT} ${rc} ${regex} ${ARGN})
  set_tests_properties(${name} PROPERTIES LABELS cli)
endfunction()

sratrl_cli_test(cli_rollout_writes_episode 0 "wrote episode 0"
  $<TARGET_FILE:sratrl> rollout --scenario lanechange --density medium --policy random --episodes 3 --seed 1
  --json-out ${CMAKE_CURRENT_BINARY_DIR}/episode.json)
set(EPISODE ${CMAKE_CURRENT_BINARY_DIR}/episode.json)
sratrl_cli_test(cli_render_frames 0 "wrote [0-9]+ frames" $<TARGET_FILE:sratrl> render ${EPISODE}
  --out ${CMAKE_CURRENT_BINARY_DIR}/frames)
sratrl_cli_test(cli_render_mp4 0 "^[0-9]+$" bash -c "'$<TARGET_FILE:sratrl>' render '${EPISODE}' --out '${CMAKE_CURRENT_BINARY_DIR}/ep.mp4' >/dev/null && ffprobe -v error -count_frames -show_entries stream=nb_read_frames -of csv=p=0 '${CMAKE_CURRENT_BINARY_DIR}/ep.mp4'")
sratrl_cli_test(cli_render_gif 0 "wrote [0-9]+ frames" $<TARGET_FILE:sratrl> render ${EPISODE}
  --out ${CMAKE_CURRENT_BINARY_DIR}/ep.gif --substeps 2)
set_tests_properties(cli_render_frames cli_render_mp4 cli_render_gif PROPERTIES DEPENDS cli_rollout_writes_episode)
sratrl_cli_test(cli_render_rejects_corrupt_file 2 "not valid JSON" $<TARGET_FILE:sratrl> render
  ${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists.txt --out ${CMAKE_CURRENT_BINARY_DIR}/bad.mp4)
sratrl_cli_test(cli_render_rejects_episode_without_steps 2 "missing key 'steps'" $<TARGET_FILE:sratrl> render
  ${CMAKE_CURRENT_SOURCE_DIR}/data/episode_without_steps.json --out ${CMAKE_CURRENT_BINARY_DIR}/bad.mp4)
sratrl_cli_test(cli_snapshots 0 "1 episodes x initial" $<TARGET_FILE:sratrl> snapshots ${EPISODE} --label random
  --out ${CMAKE_CURRENT_BINARY_DIR}/snapshots.png)
set_tests_properties(cli_snapshots PROPERTIES DEPENDS cli_rollout_writes_episode)
sratrl_cli_test(cli_rollout_record 0 "recorded 2 episodes" $<TARGET_FILE:sratrl> rollout --policy expert
  --episodes 3 --record 2 --record-dir ${CMAKE_CURRENT_BINARY_DIR}/recorded)
# The HTML viewer in a real headless Chromium (Debian's chromium).
if(SRATRL_BUILD_PYTHON)
  add_test(NAME cli_view_in_chromium COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
           ${CMAKE_CURRENT_SOURCE_DIR}/viewer_test.py)
  set_tests_properties(cli_view_in_chromium PROPERTIES LABELS cli ENVIRONMENT "SRATRL_CLI=$<TARGET_FILE:sratrl>")
endif()
sratrl_cli_test(cli_compare_highway_env 0 "^max_abs_diff=0$" $<TARGET_FILE:sratrl> compare-highway-env ${REF_CASES})
# The highway-env family (merge-v0, roundabout-v0, intersection-v0) on the network simulator: every reference file,
# from its recorded state and from its seed, bit for bit.
file(GLOB FAMILY_CASES ${SRATRL_SHARED_DIR}/reference/family/*.json)
sratrl_cli_test(cli_compare_highway_env_family 0 "^max_abs_diff=0$" $<TARGET_FILE:sratrl> compare-highway-env ${FAMILY_CASES})
# A malformed family file: one message naming the part, the documented last line not a match, exit 2.
set(FAMILY_BAD ${PROJECT_SOURCE_DIR}/tests/fuzz-regressions/family_reference)
sratrl_cli_test(cli_compare_family_names_a_route_to_a_missing_node 2 "route: node 'nowhere' is not in the env's road"
  $<TARGET_FILE:sratrl> compare-highway-env ${FAMILY_BAD}/route_to_missing_node.json)
sratrl_cli_test(cli_compare_family_names_an_unknown_lane_class 2 "lane class 'SplineLane' is not StraightLane"
  $<TARGET_FILE:sratrl> compare-highway-env ${FAMILY_BAD}/unknown_lane_class.json)
sratrl_cli_test(cli_compare_family_names_a_dangling_edge 2 "road lane 3: node 'zz' is not in the env's road"
  $<TARGET_FILE:sratrl> compare-highway-env ${FAMILY_BAD}/dangling_edge.json)
sratrl_cli_test(cli_compare_family_names_a_wrong_type 2 "'speed' is \"fast\", not a number"
  $<TARGET_FILE:sratrl> compare-highway-env ${FAMILY_BAD}/speed_is_a_string.json)
sratrl_cli_test(cli_compare_family_names_a_missing_field 2 "missing key 'initial'"
  $<TARGET_FILE:sratrl> compare-highway-env ${FAMILY_BAD}/missing_initial.json)
sratrl_cli_test(cli_compare_simd 0 "^max_abs_diff=" $<TARGET_FILE:sratrl> compare-highway-env --math simd ${REF_CASES})
sratrl_cli_test(cli_compare_rejects_corrupt_file 2 "malformed JSON"
  $<TARGET_FILE:sratrl> compare-highway-env ${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists.txt)
# A bad file among good ones: named, the others still compared, exit 2.
sratrl_cli_test(cli_compare_names_the_bad_file 2 "CMakeLists.txt: case: malformed JSON"
  $<TARGET_FILE:sratrl> compare-highway-env ${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists.txt ${REF}/case_aggr_d1.5_s0.json)
sratrl_cli_test(cli_compare_goes_on_after_a_bad_file 2 "case_aggr_d1.5_s0.json \\[from seed\\] max_abs_diff=0"
  $<TARGET_FILE:sratrl> compare-highway-env ${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists.txt ${REF}/case_aggr_d1.5_s0.json)
# Issue #15's input defects: NaN through a range, a negative or huge seed, --out onto a file or an existing run, a
# recorded episode that is not run.
if(SRATRL_WITH_TORCH)  # train and eval exist only with LibTorch
  sratrl_cli_test(cli_train_rejects_nan 105 "--cost-limit: NaN is not a value" $<TARGET_FILE:sratrl> train
    --cost-limit nan --out ${CMAKE_CURRENT_BINARY_DIR}/never)
  sratrl_cli_test(cli_train_rejects_negative_seed 105 "'-1' is not a seed" $<TARGET_FILE:sratrl> train --seed -1
    --out ${CMAKE_CURRENT_BINARY_DIR}/never)
  sratrl_cli_test(cli_eval_rejects_huge_seed 105 "'1e23' is not a seed" $<TARGET_FILE:sratrl> eval --policy idle
    --seeds 1e23 --out ${CMAKE_CURRENT_BINARY_DIR}/never)
  sratrl_cli_test(cli_train_out_onto_a_file 2 "exists and is not a folder" $<TARGET_FILE:sratrl> train
    --out ${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists.txt)
  sratrl_cli_test(cli_train_refuses_to_overwrite_a_run 2 "already holds a run: --resume continues it" bash -c
    "rm -rf '${CMAKE_CURRENT_BINARY_DIR}/overwrite_run' && '$<TARGET_FILE:sratrl>' train --steps 10 --epoch-steps 10 --update-after 5 --eval-episodes 0 --out '${CMAKE_CURRENT_BINARY_DIR}/overwrite_run' >/dev/null && exec '$<TARGET_FILE:sratrl>' train --steps 10 --epoch-steps 10 --update-after 5 --eval-episodes 0 --out '${CMAKE_CURRENT_BINARY_DIR}/overwrite_run'")
endif()
# Issue #28: the task's frontier without training (JSON layout, determinism, the figure).
add_test(NAME cli_calibrate_json_and_figure COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/calibrate_check.py
         $<TARGET_FILE:sratrl> ${CMAKE_CURRENT_BINARY_DIR}/calibrate)
set_tests_properties(cli_calibrate_json_and_figure PROPERTIES LABELS cli)
sratrl_cli_test(cli_rollout_record_episode_out_of_range 2 "--record-episode 5 is not one of the 2 episodes"
  $<TARGET_FILE:sratrl> rollout --episodes 2 --record-episode 5 --json-out ${CMAKE_CURRENT_BINARY_DIR}/never.json)
sratrl_cli_test(cli_bench_sim_rejects_zero_hz 105 "--sim-hz: Value 0 not in range" $<TARGET_FILE:sratrl> bench sim
  --sim-hz 0)
sratrl_cli_test(cli_config_folder 2 "is a folder, not a TOML file" $<TARGET_FILE:sratrl> rollout --config
  ${CMAKE_CURRENT_SOURCE_DIR})
# A config file without `scenario` applies to --scenario's preset (it meant highway-v0 whatever --scenario said).
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/no_scenario.toml "duration = 8\n")
sratrl_cli_test(cli_config_without_scenario_uses_the_given_one 0 "scenario=lanechange density=medium"
  $<TARGET_FILE:sratrl> rollout --scenario lanechange --config ${CMAKE_CURRENT_BINARY_DIR}/no_scenario.toml --episodes 1)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/highway.toml "scenario = \"highway-v0\"\n")
sratrl_cli_test(cli_config_contradicts_scenario 2 "is for scenario 'highway-v0', --scenario says 'lanechange'"
  $<TARGET_FILE:sratrl> rollout --scenario lanechange --config ${CMAKE_CURRENT_BINARY_DIR}/highway.toml)
sratrl_cli_test(cli_bad_flag 109 "episodez" $<TARGET_FILE:sratrl> rollout --episodez 3)
sratrl_cli_test(cli_unknown_scenario 2 "unknown scenario 'nope'" $<TARGET_FILE:sratrl> rollout --scenario nope)
sratrl_cli_test(cli_bad_override 2 "'lanes' = 99 is out of range \\[1, 16\\]" $<TARGET_FILE:sratrl> rollout --set lanes=99)
sratrl_cli_test(cli_bench_sim 0 "\"env_steps_per_s\"" $<TARGET_FILE:sratrl> bench sim --scenario lanechange
  --seconds 0.2 --repeats 1)
sratrl_cli_test(cli_bench_sim_batched 0 "\"threads\":2" $<TARGET_FILE:sratrl> bench sim --vehicles 50 --sim-hz 10
  --policy-hz 1 --threads 2 --seconds 0.2 --repeats 1)
sratrl_cli_test(cli_scenario_list 0 "lanechange" $<TARGET_FILE:sratrl> scenario list)
if(SRATRL_WITH_TORCH)
  set(TINY_TRAIN --epoch-steps 100 --update-after 50 --update-every 25 --updates-per-phase 5 --batch 16
      --hidden 16 --buffer 1000 --eval-episodes 1 --set duration=8 --out ${CMAKE_CURRENT_BINARY_DIR}/tiny_run)
  # train refuses to write over a run, so a rerun of the suite starts from clean run folders.
  add_test(NAME cli_train_clean COMMAND bash -c "rm -rf '${CMAKE_CURRENT_BINARY_DIR}'/tiny_run*")
  set_tests_properties(cli_train_clean PROPERTIES LABELS cli FIXTURES_SETUP tiny_runs)
  sratrl_cli_test(cli_train 0 "epoch 2/2" $<TARGET_FILE:sratrl> train ${TINY_TRAIN} --steps 200)
  sratrl_cli_test(cli_train_resume 0 "epoch 3/3" $<TARGET_FILE:sratrl> train ${TINY_TRAIN} --steps 300 --resume)
  set_tests_properties(cli_train_resume PROPERTIES DEPENDS cli_train)
  # --show-config prints a file that --train-config reads back to the same options; flags override the file.
  set(TRAIN_CFG ${CMAKE_CURRENT_BINARY_DIR}/train_config.toml)
  sratrl_cli_test(cli_train_config_round_trip 0 "^round trip ok$" bash -c "'$<TARGET_FILE:sratrl>' train --algo sratrl --no-rs --lr-critic 3e-4 --hidden-sizes 64,64,64 --set duration=8 --show-config > '${TRAIN_CFG}' && '$<TARGET_FILE:sratrl>' train --train-config '${TRAIN_CFG}' --show-config | diff - '${TRAIN_CFG}' && grep -q '^no-rs=true$' '${TRAIN_CFG}' && grep -q '^lr-critic=3e-4$' '${TRAIN_CFG}' && '$<TARGET_FILE:sratrl>' train --train-config '${TRAIN_CFG}' --lr-critic 1e-3 --show-config | grep -q '^lr-critic=1e-3$' && echo 'round trip ok'")
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/bad_train_config.toml "lr-critc = 1\n")
  sratrl_cli_test(cli_train_config_unknown_key 2 "unknown key 'lr-critc'" $<TARGET_FILE:sratrl> train
    --train-config ${CMAKE_CURRENT_BINARY_DIR}/bad_train_config.toml --out ${CMAKE_CURRENT_BINARY_DIR}/never)
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/range_train_config.toml "gamma = 1.5\n")
  sratrl_cli_test(cli_train_config_out_of_range 2 "'gamma'.*not in range" $<TARGET_FILE:sratrl> train
    --train-config ${CMAKE_CURRENT_BINARY_DIR}/range_train_config.toml --out ${CMAKE_CURRENT_BINARY_DIR}/never)
  set(RESUMED ${CMAKE_CURRENT_BINARY_DIR}/resumed_run)
  # --resume with other settings than the run's is refused, naming each differing key (issue #15).
  set(MISMATCH ${CMAKE_CURRENT_BINARY_DIR}/resume_mismatch)
  set(MISMATCH_TRAIN train --epoch-steps 100 --update-after 50 --hidden 16 --batch 16 --eval-episodes 0 --set duration=8)
  string(REPLACE ";" " " MISMATCH_ARGS "${MISMATCH_TRAIN}")
  sratrl_cli_test(cli_train_resume_refuses_other_settings 2
    "started with other settings: algo \\(\"sac-lag\" -> \"sratrl\"\\), buffer_capacity \\(1000000 -> 5000\\), episode_steps \\(8 -> 9\\), seed \\(0 -> 3\\).*env duration \\(8.0 -> 9.0\\)"
    bash -c "rm -rf '${MISMATCH}' && '$<TARGET_FILE:sratrl>' ${MISMATCH_ARGS} --steps 100 --out '${MISMATCH}' >/dev/null && exec '$<TARGET_FILE:sratrl>' ${MISMATCH_ARGS} --steps 200 --algo sratrl --teacher '${MISMATCH}' --buffer 5000 --seed 3 --set duration=9 --out '${MISMATCH}' --resume")
  # A run started in bf16 resumes in bf16 without the flag (the fp32 default would be refused as a changed key). On a
  # CPU without bf16 the run is fp32 from the start, and the test shows only that it resumes.
  set(PRECISION_RUN ${CMAKE_CURRENT_BINARY_DIR}/precision_run)
  sratrl_cli_test(cli_train_resume_keeps_the_runs_precision 0 "\"precision\": \"(bf16|fp32)\""
    bash -c "rm -rf '${PRECISION_RUN}' && '$<TARGET_FILE:sratrl>' ${MISMATCH_ARGS} --steps 100 --precision bf16 --out '${PRECISION_RUN}' >/dev/null 2>&1 && '$<TARGET_FILE:sratrl>' ${MISMATCH_ARGS} --steps 200 --out '${PRECISION_RUN}' --resume >/dev/null && grep precision '${PRECISION_RUN}/train.json'")
  sratrl_cli_test(cli_train_resume_says_where 0 "continuing at epoch 2 of 2" bash -c "rm -rf '${RESUMED}' && '$<TARGET_FILE:sratrl>' train --epoch-steps 100 --update-after 50 --hidden 16 --batch 16 --eval-episodes 1 --set duration=8 --steps 100 --out '${RESUMED}' >/dev/null && '$<TARGET_FILE:sratrl>' train --epoch-steps 100 --update-after 50 --hidden 16 --batch 16 --eval-episodes 1 --set duration=8 --steps 200 --out '${RESUMED}' --resume")
  sratrl_cli_test(cli_train_resume_without_run 2 "no checkpoint" $<TARGET_FILE:sratrl> train --steps 10
    --out ${CMAKE_CURRENT_BINARY_DIR}/no_such_run --resume)
  sratrl_cli_test(cli_bench_sac 0 "\"grad_step_ms\"" $<TARGET_FILE:sratrl> bench sac --hidden 32 --batch 32
    --seconds 0.2 --repeats 1)
endif()
if(SRATRL_WITH_TORCH)
  sratrl_cli_test(cli_eval 0 "recorded 3 episodes" $<TARGET_FILE:sratrl> eval --run ${CMAKE_CURRENT_BINARY_DIR}/tiny_run
    --episodes 2 --seeds 0,1 --density high --record 3)
  sratrl_cli_test(cli_export 0 "wrote" $<TARGET_FILE:sratrl> export --run ${CMAKE_CURRENT_BINARY_DIR}/tiny_run
    --out ${CMAKE_CURRENT_BINARY_DIR}/tiny_policy.pt)
  set_tests_properties(cli_eval cli_export PROPERTIES DEPENDS cli_train_resume)
endif()
if(SRATRL_WITH_TORCH)
  sratrl_cli_test(cli_eval_scripted 0 "keep-right" $<TARGET_FILE:sratrl> eval --policy keep-right --episodes 2
    --seeds 0 --out ${CMAKE_CURRENT_BINARY_DIR}/eval_keep_right)
  sratrl_cli_test(cli_eval_needs_one_source 2 "exactly one of --run and --policy" $<TARGET_FILE:sratrl> eval
    --episodes 2)
  # NGSIM replay (Table III): a trained policy and the expert on real windows, both episode modes; bad input named.
  set(WINDOWS ${SRATRL_SHARED_DIR}/data/ngsim/commonroad)
  sratrl_cli_test(cli_eval_ngsim 0 "ngsim \\(continue, 2 windows x 1 seeds\\)" $<TARGET_FILE:sratrl> eval
    --run ${CMAKE_CURRENT_BINARY_DIR}/tiny_run --ngsim ${WINDOWS}/USA_US101-6_2_T-1.xml ${WINDOWS}/NGSIM_US101_1.xml
    --seeds 0 --out ${CMAKE_CURRENT_BINARY_DIR}/tiny_ngsim)
  set_tests_properties(cli_eval_ngsim PROPERTIES DEPENDS cli_train_resume)
  # Theorem 1: the tiny run as its own teacher (zero bound), and a run without a teacher named.
  sratrl_cli_test(cli_bound 0 "bound = 0 " $<TARGET_FILE:sratrl> bound --run ${CMAKE_CURRENT_BINARY_DIR}/tiny_run
    --teacher ${CMAKE_CURRENT_BINARY_DIR}/tiny_run --tau 0 --episodes 2 --out ${CMAKE_CURRENT_BINARY_DIR}/bound.json)
  sratrl_cli_test(cli_bound_needs_teacher 2 "names no teacher: give --teacher" $<TARGET_FILE:sratrl> bound
    --run ${CMAKE_CURRENT_BINARY_DIR}/tiny_run --tau 0 --episodes 1 --out ${CMAKE_CURRENT_BINARY_DIR}/bound.json)
  # The tiny run is SAC-Lag: its bound is of a hypothetical mixture, said and recorded (issue #31).
  sratrl_cli_test(cli_bound_says_a_mixture_is_hypothetical 0 "is a sac-lag run, which never handed control to a teacher"
    $<TARGET_FILE:sratrl> bound --run ${CMAKE_CURRENT_BINARY_DIR}/tiny_run --teacher ${CMAKE_CURRENT_BINARY_DIR}/tiny_run
    --tau 0 --episodes 1 --out ${CMAKE_CURRENT_BINARY_DIR}/bound_hypothetical.json)
  set_tests_properties(cli_bound cli_bound_needs_teacher cli_bound_says_a_mixture_is_hypothetical PROPERTIES
                       DEPENDS cli_train_resume)
  sratrl_cli_test(cli_eval_ngsim_expert 0 "ngsim \\(recording, 1 windows x 1 seeds\\)" $<TARGET_FILE:sratrl> eval
    --policy expert --ngsim ${WINDOWS}/USA_US101-8_1_T-1.xml --seeds 0 --out ${CMAKE_CURRENT_BINARY_DIR}/expert_ngsim)
  sratrl_cli_test(cli_eval_ngsim_raw 0 "ngsim \\(recording, 2 windows x 1 seeds\\)" $<TARGET_FILE:sratrl> eval
    --policy expert --ngsim ${SRATRL_SHARED_DIR}/data/ngsim/us101_leader_follower_pair.csv --raw-egos 2 --seeds 0
    --out ${CMAKE_CURRENT_BINARY_DIR}/raw_ngsim)
  sratrl_cli_test(cli_eval_ngsim_missing 2 "nowhere.xml: no such file or folder" $<TARGET_FILE:sratrl> eval
    --policy idle --ngsim ${CMAKE_CURRENT_BINARY_DIR}/nowhere.xml --out ${CMAKE_CURRENT_BINARY_DIR}/none)
  sratrl_cli_test(cli_eval_ngsim_malformed 2 "bad_window.xml: line 1: XML error" bash -c
    "printf '<commonRoad><lanelet id=\\\"1\\\">' > '${CMAKE_CURRENT_BINARY_DIR}/bad_window.xml' && exec '$<TARGET_FILE:sratrl>' eval --policy idle --ngsim '${CMAKE_CURRENT_BINARY_DIR}/bad_window.xml' --out '${CMAKE_CURRENT_BINARY_DIR}/none'")
endif()
if(SRATRL_WITH_TORCH)
  # The teacher-guided methods and PPO through the CLI, with the tiny run above as the teacher.
  sratrl_cli_test(cli_train_sratrl 0 "epoch 1/1" $<TARGET_FILE:sratrl> train --algo sratrl
    --teacher ${CMAKE_CURRENT_BINARY_DIR}/tiny_run --no-cw ${TINY_TRAIN}_sratrl --steps 100)
  sratrl_cli_test(cli_train_egpo 0 "epoch 1/1" $<TARGET_FILE:sratrl> train --algo egpo
    --teacher ${CMAKE_CURRENT_BINARY_DIR}/tiny_run ${TINY_TRAIN}_egpo --steps 100)
  sratrl_cli_test(cli_train_ft 0 "epoch 1/1" $<TARGET_FILE:sratrl> train --algo ft
    --teacher ${CMAKE_CURRENT_BINARY_DIR}/tiny_run ${TINY_TRAIN}_ft --steps 100)
  set_tests_properties(cli_train_sratrl cli_train_egpo cli_train_ft PROPERTIES DEPENDS cli_train_resume)
  # A teacher that reads another observation width is refused, not read past the student's buffer (issue #15).
  set(NARROW ${CMAKE_CURRENT_BINARY_DIR}/teacher_3_vehicles)
  sratrl_cli_test(cli_train_teacher_obs_width 2 "reads 15 observation values per state, the environment gives 25"
    bash -c "rm -rf '${NARROW}' && '$<TARGET_FILE:sratrl>' train --steps 10 --epoch-steps 10 --update-after 5 --eval-episodes 0 --hidden 16 --set observation_vehicles=3 --out '${NARROW}' >/dev/null && rm -rf '${NARROW}_student' && exec '$<TARGET_FILE:sratrl>' train --algo sratrl --teacher '${NARROW}' --steps 10 --epoch-steps 10 --update-after 5 --eval-episodes 0 --hidden 16 --out '${NARROW}_student'")
  sratrl_cli_test(cli_eval_policy_obs_width 2 "the policy reads 25 observation values per state, the environment gives 15"
    $<TARGET_FILE:sratrl> eval --run ${CMAKE_CURRENT_BINARY_DIR}/tiny_run --episodes 1 --seeds 0
    --set observation_vehicles=3 --out ${CMAKE_CURRENT_BINARY_DIR}/narrow_eval)
  set_tests_properties(cli_eval_policy_obs_width PROPERTIES DEPENDS cli_train_resume)
  sratrl_cli_test(cli_train_ppo_pid 0 "epoch 1/1" $<TARGET_FILE:sratrl> train --algo ppo-lag --lagrangian pid
    ${TINY_TRAIN}_ppo --steps 100)
  set_tests_properties(cli_train cli_train_sratrl cli_train_egpo cli_train_ft cli_train_ppo_pid PROPERTIES
                       FIXTURES_REQUIRED tiny_runs)
  sratrl_cli_test(cli_train_sratrl_needs_teacher 2 "needs --teacher" $<TARGET_FILE:sratrl> train --algo sratrl
    --steps 10 --out ${CMAKE_CURRENT_BINARY_DIR}/no_teacher_run)
  sratrl_cli_test(cli_train_teacher_not_a_run 2 "train.json" $<TARGET_FILE:sratrl> train --algo egpo
    --teacher ${CMAKE_CURRENT_BINARY_DIR}/no_such_teacher --steps 10 --out ${CMAKE_CURRENT_BINARY_DIR}/egpo_bad)
  sratrl_cli_test(cli_reproduce_jobs_die_with_it 0 "jobs died with reproduce"
    ${CMAKE_CURRENT_SOURCE_DIR}/reproduce_children_die.sh $<TARGET_FILE:sratrl>)
endif()
sratrl_cli_test(cli_reproduce_bad_budget 105 "budget" $<TARGET_FILE:sratrl> reproduce --budget huge)
sratrl_cli_test(cli_reproduce_dry_run 0 "train teacher_s0" $<TARGET_FILE:sratrl> reproduce --budget full --dry-run)
sratrl_cli_test(cli_reproduce_slurm 0 "submit.sh" $<TARGET_FILE:sratrl> reproduce --budget quick
  --out ${CMAKE_CURRENT_BINARY_DIR}/slurm_out --emit-slurm ${CMAKE_CURRENT_BINARY_DIR}/slurm)
sratrl_cli_test(cli_report_without_runs 2 "no runs folder" $<TARGET_FILE:sratrl> report
  ${CMAKE_CURRENT_BINARY_DIR}/no_such_folder)
# Issue #31: values nobody means are refused with one message; so are options that do nothing in the run.
sratrl_cli_test(cli_integer_flags_are_decimal_digits 105 "'0x10' is not a whole number of decimal digits"
  $<TARGET_FILE:sratrl> rollout --episodes 0x10)
sratrl_cli_test(cli_integer_flags_refuse_blanks 105 "' 5' is not a whole number" $<TARGET_FILE:sratrl> rollout
  --episodes " 5")
sratrl_cli_test(cli_integer_flags_say_how_to_write_1e3 105 "'1e3' is not a whole number of decimal digits: write 1000"
  $<TARGET_FILE:sratrl> rollout --episodes 1e3)
sratrl_cli_test(cli_integer_flags_refuse_negatives 105 "--episodes: '-3' is not a whole number" $<TARGET_FILE:sratrl>
  rollout --episodes -3)
sratrl_cli_test(cli_empty_values_are_refused 105 "--density: an empty value" bash -c
  "exec '$<TARGET_FILE:sratrl>' rollout --density ''")
sratrl_cli_test(cli_nan_is_no_tolerance 105 "--tolerance: NaN is not a value" $<TARGET_FILE:sratrl>
  compare-highway-env --tolerance nan ${REF}/case_aggr_d1.5_s0.json)
sratrl_cli_test(cli_density_on_highway_env_traffic 2 "density 'low' does nothing here" $<TARGET_FILE:sratrl> rollout
  --scenario highway-v0 --density low)
sratrl_cli_test(cli_density_label_follows_its_spacing 0 "density=custom" $<TARGET_FILE:sratrl> rollout
  --density low --set spacing_zeta=0.6 --episodes 1)
string(REPEAT ".a" 100000 DEEP_KEY)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/deep_key.toml "[a${DEEP_KEY}]\nx = 1\n")
sratrl_cli_test(cli_config_deep_key_is_refused 2 "deep_key.toml:1: a key or table header of more than 16 dotted"
  $<TARGET_FILE:sratrl> scenario check ${CMAKE_CURRENT_BINARY_DIR}/deep_key.toml)
sratrl_cli_test(cli_rollout_config_deep_key_is_refused 2 "deep_key.toml:1: a key or table header"
  $<TARGET_FILE:sratrl> rollout --config ${CMAKE_CURRENT_BINARY_DIR}/deep_key.toml)
if(SRATRL_WITH_TORCH)
  sratrl_cli_test(cli_train_config_deep_key_is_refused 2 "--train-config .*deep_key.toml:1: a key or table header"
    $<TARGET_FILE:sratrl> train --train-config ${CMAKE_CURRENT_BINARY_DIR}/deep_key.toml
    --out ${CMAKE_CURRENT_BINARY_DIR}/never)
  sratrl_cli_test(cli_train_refuses_a_sratrl_option_elsewhere 2 "--r-star does nothing with --algo sac-lag \\(it is a 'sratrl' option\\)"
    $<TARGET_FILE:sratrl> train --r-star 0.2 --out ${CMAKE_CURRENT_BINARY_DIR}/never)
  sratrl_cli_test(cli_train_refuses_a_teacher_it_ignores 2 "--teacher does nothing with --algo ppo-lag"
    $<TARGET_FILE:sratrl> train --algo ppo-lag --teacher ${CMAKE_CURRENT_BINARY_DIR} --out ${CMAKE_CURRENT_BINARY_DIR}/never)
  sratrl_cli_test(cli_train_refuses_pid_gains_of_naive 2 "--pid-kp does nothing with --algo ppo-lag --lagrangian naive"
    $<TARGET_FILE:sratrl> train --algo ppo-lag --pid-kp 2 --out ${CMAKE_CURRENT_BINARY_DIR}/never)
  sratrl_cli_test(cli_train_refuses_lagrangian_outside_ppo 2 "--lagrangian does nothing with --algo sratrl"
    $<TARGET_FILE:sratrl> train --algo sratrl --lagrangian pid --out ${CMAKE_CURRENT_BINARY_DIR}/never)
  sratrl_cli_test(cli_train_refuses_the_engine_for_ppo 2 "--engine does nothing with --algo ppo-lag"
    $<TARGET_FILE:sratrl> train --algo ppo-lag --engine native --out ${CMAKE_CURRENT_BINARY_DIR}/never)
  sratrl_cli_test(cli_train_refuses_parallel_critics_on_the_native_engine 2 "--parallel-critics: the torch engine's option"
    $<TARGET_FILE:sratrl> train --engine native --parallel-critics --out ${CMAKE_CURRENT_BINARY_DIR}/never)
  sratrl_cli_test(cli_train_refuses_parallel_critics_on_the_default_engine 2 "in turn\\). add --engine torch"
    $<TARGET_FILE:sratrl> train --parallel-critics --out ${CMAKE_CURRENT_BINARY_DIR}/never)
  sratrl_cli_test(cli_bench_sac_refuses_the_torch_steps_options_on_native 2 "--autograd: an option of the torch engine's step \\(add --engine torch\\)"
    $<TARGET_FILE:sratrl> bench sac --autograd --seconds 0.1)
  sratrl_cli_test(cli_train_trains_on_the_native_engine_by_default 0 "engine=\"native\""
    $<TARGET_FILE:sratrl> train --algo sratrl --show-config)
  sratrl_cli_test(cli_train_refuses_tau_fixed_with_ci 2 "--tau-fixed does nothing with --algo sratrl \\(it is a 'sratrl --no-ci' option\\)"
    $<TARGET_FILE:sratrl> train --algo sratrl --tau-fixed 0.2 --out ${CMAKE_CURRENT_BINARY_DIR}/never)
  sratrl_cli_test(cli_train_refuses_gamma_1_with_a_bootstrapped_budget 2 "the cost budget \\(d/T\\)/\\(1 - gamma\\) is infinite"
    $<TARGET_FILE:sratrl> train --gamma 1 --cost-horizon bootstrap --out ${CMAKE_CURRENT_BINARY_DIR}/never)
  # A --show-config file of one method starts another: its default values set nothing.
  set(DEFAULTS_RUN ${CMAKE_CURRENT_BINARY_DIR}/from_sratrl_defaults)
  sratrl_cli_test(cli_train_config_defaults_set_nothing 0 "epoch 1/1" bash -c "rm -rf '${DEFAULTS_RUN}' && '$<TARGET_FILE:sratrl>' train --algo sratrl --show-config > '${DEFAULTS_RUN}.toml' && exec '$<TARGET_FILE:sratrl>' train --train-config '${DEFAULTS_RUN}.toml' --algo sac-lag --steps 10 --epoch-steps 10 --update-after 5 --eval-episodes 0 --hidden 16 --out '${DEFAULTS_RUN}'")
endif()
if(SRATRL_WITH_TORCH)
  # A resume with another --steps is the run's new plan (recorded), never a cut; a run stopped before its first
  # checkpoint starts afresh.
  sratrl_cli_test(cli_train_resume_records_the_new_plan 0 "\"total_steps_before\": 200"
    grep -A5 plan_changes ${CMAKE_CURRENT_BINARY_DIR}/tiny_run/train.json)
  sratrl_cli_test(cli_train_resume_refuses_to_cut_a_run 2 "--resume --steps 100: .* has trained 300 steps already"
    $<TARGET_FILE:sratrl> train ${TINY_TRAIN} --steps 100 --resume)
  set_tests_properties(cli_train_resume_records_the_new_plan cli_train_resume_refuses_to_cut_a_run PROPERTIES
                       DEPENDS cli_train_resume)
  # A kill in the first epoch leaves train.json, config.toml and timing.csv: actor.pt, metrics.csv and episodes.csv
  # come after the first checkpoint (a folder holding them without a checkpoint is a finished run: cli_data_loss).
  set(FIRST_EPOCH ${CMAKE_CURRENT_BINARY_DIR}/stopped_in_first_epoch)
  sratrl_cli_test(cli_train_resume_before_the_first_checkpoint_starts_afresh 0 "starting it afresh"
    bash -c "rm -rf '${FIRST_EPOCH}' && '$<TARGET_FILE:sratrl>' ${MISMATCH_ARGS} --steps 100 --out '${FIRST_EPOCH}' >/dev/null && rm '${FIRST_EPOCH}/checkpoint.pt' '${FIRST_EPOCH}/metrics.csv' '${FIRST_EPOCH}/actor.pt' '${FIRST_EPOCH}/episodes.csv' && exec '$<TARGET_FILE:sratrl>' ${MISMATCH_ARGS} --steps 100 --out '${FIRST_EPOCH}' --resume")
endif()
if(SRATRL_WITH_TORCH)
  # The teacher is recorded by its content: replacing its files under a student refuses the student's resume.
  set(SWAP ${CMAKE_CURRENT_BINARY_DIR}/teacher_swap)
  sratrl_cli_test(cli_train_resume_refuses_a_changed_teacher 2 "teacher_digest \\(\"crc32:[0-9a-f]+\" -> \"crc32:[0-9a-f]+\"\\)"
    bash -c "rm -rf '${SWAP}' && mkdir -p '${SWAP}' && T1='${SWAP}/teacher_1' T2='${SWAP}/teacher_2' && '$<TARGET_FILE:sratrl>' ${MISMATCH_ARGS} --steps 100 --seed 1 --out $T1 >/dev/null && '$<TARGET_FILE:sratrl>' ${MISMATCH_ARGS} --steps 100 --seed 2 --out $T2 >/dev/null && cp -r '${SWAP}/teacher_1' '${SWAP}/teacher' && '$<TARGET_FILE:sratrl>' ${MISMATCH_ARGS} --algo sratrl --teacher '${SWAP}/teacher' --steps 100 --out '${SWAP}/student' >/dev/null && cp '${SWAP}/teacher_2/'* '${SWAP}/teacher/' && exec '$<TARGET_FILE:sratrl>' ${MISMATCH_ARGS} --algo sratrl --teacher '${SWAP}/teacher' --steps 200 --out '${SWAP}/student' --resume")
endif()
# reproduce into a folder of another plan's results refuses, naming the job and option.
set(OTHER_PLAN ${CMAKE_CURRENT_BINARY_DIR}/other_plan)
sratrl_cli_test(cli_reproduce_refuses_another_plans_results 2 "train teacher_s0 .*--steps \\(7 -> "
  bash -c "rm -rf '${OTHER_PLAN}' && mkdir -p '${OTHER_PLAN}/runs/teacher_s0' && echo '{\"total_steps\": 7}' > '${OTHER_PLAN}/runs/teacher_s0/train.json' && exec '$<TARGET_FILE:sratrl>' reproduce --budget quick --out '${OTHER_PLAN}'")
# Every writer creates the folder of its output path (render's ffmpeg did not).
sratrl_cli_test(cli_render_creates_the_folder_of_its_video 0 "^[0-9]+$" bash -c "rm -rf '${CMAKE_CURRENT_BINARY_DIR}/new_folder' && '$<TARGET_FILE:sratrl>' render '${EPISODE}' --out '${CMAKE_CURRENT_BINARY_DIR}/new_folder/a/ep.mp4' >/dev/null && ffprobe -v error -count_frames -show_entries stream=nb_read_frames -of csv=p=0 '${CMAKE_CURRENT_BINARY_DIR}/new_folder/a/ep.mp4'")
set_tests_properties(cli_render_creates_the_folder_of_its_video PROPERTIES DEPENDS cli_rollout_writes_episode)
sratrl_cli_test(cli_scenario_show_lists_each_keys_range 0 "lanes = 4  # number of lanes  \\(range \\[1, 16\\]\\)"
  $<TARGET_FILE:sratrl> scenario show --scenario lanechange)
# Issue #41's data-loss and crash classes: outputs that are not regular files, --resume of a finished run without a
# checkpoint, a casual evaluation over the recorded one, a report mixing protocols, compare's last line.
sratrl_cli_test(cli_data_loss_refused 0 "all refused, nothing changed" ${CMAKE_CURRENT_SOURCE_DIR}/data_loss.sh
  $<TARGET_FILE:sratrl> ${CMAKE_CURRENT_BINARY_DIR}/data_loss)
# The family at the command line: a random driver through each env, and the drivers it does not have refused.
foreach(env merge-v0 roundabout-v0 intersection-v0)
  sratrl_cli_test(cli_rollout_${env} 0 "# mean return=[-0-9.]+ crash_ratio" $<TARGET_FILE:sratrl> rollout
    --scenario ${env} --policy random --episodes 3 --seed 4)
endforeach()
sratrl_cli_test(cli_rollout_family_refuses_the_expert 2 "merge-v0 has the idle and random drivers" $<TARGET_FILE:sratrl>
  rollout --scenario merge-v0 --policy expert)
sratrl_cli_test(cli_bench_sim_family 0 "\"scenario\":\"intersection-v0\"" $<TARGET_FILE:sratrl> bench sim
  --scenario intersection-v0 --seconds 0.2 --repeats 1)
# Numbers CLI11 would read otherwise than written: a leading zero (octal), a hexadecimal float.
sratrl_cli_test(cli_refuses_a_leading_zero 105 "'0700' has a leading zero \\(it would be read as octal\\): write 700"
  $<TARGET_FILE:sratrl> rollout --policy idle --episodes 0700)
sratrl_cli_test(cli_refuses_a_seed_with_a_leading_zero 105 "'010' has a leading zero" $<TARGET_FILE:sratrl> rollout
  --policy idle --seed 010)
sratrl_cli_test(cli_refuses_a_hexadecimal_float 105 "'0x1p0' is a hexadecimal number" $<TARGET_FILE:sratrl> bench sim
  --seconds 0x1p0)
# A list given a value twice.
sratrl_cli_test(cli_refuses_a_duplicate_in_a_list 2 "--caution: 2 is given twice" $<TARGET_FILE:sratrl> calibrate
  --episodes 1 --caution 1,2,2)
sratrl_cli_test(cli_refuses_density_twice 2 "--density high and --set density=low: give the density once"
  $<TARGET_FILE:sratrl> rollout --density high --set density=low)
if(SRATRL_WITH_TORCH)
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/string_steps.toml "steps = \"1000\"\n")
  sratrl_cli_test(cli_train_config_refuses_a_number_as_a_string 2 "'steps' is a string, not a number"
    $<TARGET_FILE:sratrl> train --train-config ${CMAKE_CURRENT_BINARY_DIR}/string_steps.toml --out ${CMAKE_CURRENT_BINARY_DIR}/never)
  sratrl_cli_test(cli_train_refuses_a_deep_network 2 "--hidden-sizes: 17 layers \\(at most 16\\)" $<TARGET_FILE:sratrl>
    train --hidden-sizes 8,8,8,8,8,8,8,8,8,8,8,8,8,8,8,8,8 --out ${CMAKE_CURRENT_BINARY_DIR}/never)
endif()
# Raw NGSIM rows whose speed is NaN or whose lane is not one of US-101's: refused with the line and the column.
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/ngsim_nan_speed.csv
  "vehicle_id,global_time,local_x,local_y,v_vel,v_acc,v_length,v_width,lane_id,preceding,space_headway,time_headway,location\n9,1118847854800,4.801,123.182,5.07,-1.88,13.0,5.9,1,5,26.0,5.13,us-101\n9,1118847854900,4.798,123.662,nan,0.45,13.0,5.9,1,5,25.52,5.12,us-101\n")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/ngsim_lane_12.csv
  "vehicle_id,global_time,local_x,local_y,v_vel,v_acc,v_length,v_width,lane_id,preceding,space_headway,time_headway,location\n9,1118847854800,4.801,123.182,5.07,-1.88,13.0,5.9,12,5,26.0,5.13,us-101\n")
if(SRATRL_WITH_TORCH)
  sratrl_cli_test(cli_ngsim_raw_refuses_a_nan_speed 2 "line 3: column 'v_Vel' is nan, not a speed" $<TARGET_FILE:sratrl>
    eval --policy idle --ngsim ${CMAKE_CURRENT_BINARY_DIR}/ngsim_nan_speed.csv --out ${CMAKE_CURRENT_BINARY_DIR}/never)
  sratrl_cli_test(cli_ngsim_raw_refuses_an_unknown_lane 2 "column 'Lane_ID' is 12, not one of US-101's lanes"
    $<TARGET_FILE:sratrl> eval --policy idle --ngsim ${CMAKE_CURRENT_BINARY_DIR}/ngsim_lane_12.csv
    --out ${CMAKE_CURRENT_BINARY_DIR}/never)
endif()
sratrl_cli_test(cli_refuses_an_empty_list_item 2 "--caution 1,,2: an empty item in the comma-separated list"
  $<TARGET_FILE:sratrl> calibrate --episodes 1 --caution 1,,2)
sratrl_cli_test(cli_rollout_refuses_a_record_dir_without_record 2 "--record-dir names the folder of --record N"
  $<TARGET_FILE:sratrl> rollout --episodes 1 --record-dir ${CMAKE_CURRENT_BINARY_DIR}/never)
