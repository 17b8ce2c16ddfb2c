#!/usr/bin/env bash
# Runs every libFuzzer harness (fuzz/, built by `cmake --preset fuzz && cmake --build build-fuzz`) for SECONDS each
# on seed corpora made from real files: the repository's run files and configs, ../shared's CommonRoad windows,
# raw NGSIM samples and highway-env reference cases, a recorded episode, plus a few small hand-written inputs.
# Prints executions and coverage per harness (one TSV line each); exits non-zero on any finding (crash, sanitizer
# report, leak, timeout, uncaught exception), with the input saved under BUILD/fuzz-artifacts/.
# SEED (default 0: libFuzzer picks one) fixes the mutation sequence, so that a finding of a short run (CI's, with
# SEED=1) comes back when the same command is run on the same commit.
# The checkpoint harness needs LibTorch and is built by its own preset (`cmake --preset fuzz-torch && cmake --build
# --preset fuzz-torch`, TORCH_BUILD); it runs when named, or with the others when its binary exists.
#   scripts/fuzz.sh [SECONDS] [HARNESS...]      environment: BUILD (build-fuzz), TORCH_BUILD (build-fuzz-torch),
#                                               SHARED (../shared), JOBS, SEED, RUNS (stop after RUNS inputs)
set -euo pipefail
cd "$(dirname "$0")/.."
SECS=${1:-30}
shift || true
BUILD=${BUILD:-build-fuzz}
TORCH_BUILD=${TORCH_BUILD:-build-fuzz-torch}
SHARED=${SHARED:-../shared}
HARNESSES=("$@")
if ((${#HARNESSES[@]} == 0)); then
  HARNESSES=(env_config override episode_json reference_json family_reference commonroad ngsim_raw run_files)
  [[ -x $TORCH_BUILD/fuzz/fuzz_checkpoint ]] && HARNESSES+=(checkpoint)
fi
binary() { [[ $1 == checkpoint ]] && echo "$TORCH_BUILD/fuzz/fuzz_$1" || echo "$BUILD/fuzz/fuzz_$1"; }
CORPUS=$BUILD/fuzz-corpus
ART=$BUILD/fuzz-artifacts
mkdir -p "$ART"

seed() {  # seed HARNESS FILE...: copies the files in (never into the repository)
  local h=$1
  shift
  mkdir -p "$CORPUS/$h"
  for f in "$@"; do [[ -f $f ]] && cp -f "$f" "$CORPUS/$h/$(basename "$f")"; done
  return 0
}
text() {  # text HARNESS NAME CONTENT
  mkdir -p "$CORPUS/$1"
  printf '%s' "$3" > "$CORPUS/$1/$2"
}

# env config: every registered scenario as TOML, and the run configs in the repository.
for s in highway-v0 highway-fast-v0 lanechange source; do
  mkdir -p "$CORPUS/env_config"
  "$BUILD/apps/sratrl" scenario show --scenario "$s" > "$CORPUS/env_config/$s.toml" 2>/dev/null || true
done
seed env_config docs/results/main-1e5-s9/runs/sratrl_s0/config.toml docs/results/d-sweep/d2_s0/config.toml
text override basic $'lanes=3\ndensity=high\ntarget_speeds=[10,15,20]\nreward="lanechange"\nduration=8'
text override bad $'lanes=-1\nnope=3\nt_safe=nan\nvehicles_count=1e9'
# episode JSON: a recorded rollout.
mkdir -p "$CORPUS/episode_json"
"$BUILD/apps/sratrl" rollout --scenario lanechange --policy random --episodes 1 --seed 3 \
  --json-out "$CORPUS/episode_json/rollout.json" > /dev/null 2>&1 || true
seed reference_json "$SHARED"/reference/highway/case_slow_d1_s0.json
# ... and the same case cut to its first 2 actions (50 KB, a few ms per input instead of ~10: a whole case simulates
# 40 steps), so that the fuzzer spends its time in the reader rather than in the simulator.
[[ -f $SHARED/reference/highway/case_slow_d1_s0.json ]] && python3 -c '
import json, sys
case = json.load(open(sys.argv[1]))
case["actions"], case["steps"] = case["actions"][:2], case["steps"][:3]
case["frames"] = [f for f in case["frames"] if f["frame"] < 20]
json.dump(case, open(sys.argv[2], "w"), separators=(",", ":"))' \
  "$SHARED/reference/highway/case_slow_d1_s0.json" "$CORPUS/reference_json/case_slow_2_steps.json"
# The family: a merge-v0 and an intersection-v0 file cut to their first 2 steps (the reader, not the simulator).
mkdir -p "$CORPUS/family_reference"
for f in "$SHARED"/reference/family/merge-v0_s0_mixed.json "$SHARED"/reference/family/intersection-v0_s1_mixed.json; do
  [[ -f $f ]] && python3 -c '
import json, sys
case = json.load(open(sys.argv[1]))
case["steps"], case["frames"] = case["steps"][:2], case["frames"][:3]
json.dump(case, open(sys.argv[2], "w"), separators=(",", ":"))' "$f" "$CORPUS/family_reference/$(basename "$f")"
done
# CommonRoad: the smallest real windows and a minimal valid one.
seed commonroad "$SHARED"/data/ngsim/commonroad/USA_US101-1_2_T-1.xml "$SHARED"/data/ngsim/commonroad/USA_US101-8_2_T-1.xml
text commonroad tiny.xml '<commonRoad commonRoadVersion="2020a" benchmarkID="tiny" timeStepSize="0.1"><lanelet id="1"><leftBound><point><x>0</x><y>2</y></point><point><x>100</x><y>2</y></point></leftBound><rightBound><point><x>0</x><y>-2</y></point><point><x>100</x><y>-2</y></point></rightBound><adjacentRight ref="2" drivingDir="same"/></lanelet><lanelet id="2"><leftBound><point><x>0</x><y>-2</y></point><point><x>100</x><y>-2</y></point></leftBound><rightBound><point><x>0</x><y>-6</y></point><point><x>100</x><y>-6</y></point></rightBound><adjacentLeft ref="1" drivingDir="same"/></lanelet><dynamicObstacle id="7"><type>car</type><shape><rectangle><length>4.5</length><width>1.8</width></rectangle></shape><initialState><position><point><x>20</x><y>0</y></point></position><orientation><exact>0</exact></orientation><time><exact>0</exact></time><velocity><exact>10</exact></velocity></initialState><trajectory><state><position><point><x>21</x><y>0</y></point></position><orientation><exact>0</exact></orientation><time><exact>1</exact></time><velocity><exact>10</exact></velocity></state></trajectory></dynamicObstacle><planningProblem id="9"><initialState><position><point><x>0</x><y>-4</y></point></position><orientation><exact>0</exact></orientation><time><exact>0</exact></time><velocity><exact>12</exact></velocity></initialState></planningProblem></commonRoad>'
# Raw NGSIM: the leader/follower pair, and the head of the 200-vehicle file (small enough to mutate quickly).
seed ngsim_raw "$SHARED"/data/ngsim/us101_leader_follower_pair.csv
mkdir -p "$CORPUS/ngsim_raw"
[[ -f $SHARED/data/ngsim/us101_200veh_149frame_tracks.csv ]] &&
  head -n 60 "$SHARED/data/ngsim/us101_200veh_149frame_tracks.csv" > "$CORPUS/ngsim_raw/head200veh.csv"
# Run files: one real run's files joined by the harness's separator.
r=docs/results/main-1e5-s9/runs/sratrl_s0
mkdir -p "$CORPUS/run_files"
{
  head -n 5 "$r/metrics.csv"; printf '\n@@\n'; cat "$r/train.json"; printf '\n@@\n'; head -n 4 "$r/timing.csv"
  printf '\n@@\n'; cat "$r/eval_lanechange_medium.json"; printf '\n@@\n'
  head -n 6 docs/results/ngsim/runs/sratrl_s0/eval_ngsim.csv; printf '\n@@\n'; cat docs/results/theorem1/sratrl_s0_bound.json
} > "$CORPUS/run_files/sratrl_s0.txt"

# Checkpoints: the harness trains its own tiny SAC-Lag and PPO-Lag runs and writes their files as seeds.
for h in "${HARNESSES[@]}"; do
  [[ $h == checkpoint ]] && SRATRL_FUZZ_SEEDS=$CORPUS/checkpoint "$(binary checkpoint)" > /dev/null 2>&1
done

# Every input that once found a bug (the CTest regression inputs) seeds its harness too.
for h in "${HARNESSES[@]}"; do seed "$h" tests/fuzz-regressions/"$h"/*; done
export ASAN_SYMBOLIZER_PATH=${ASAN_SYMBOLIZER_PATH:-/usr/lib/llvm-16/bin/llvm-symbolizer}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1}

status=0
printf 'harness\tseconds\texecutions\texec/s\tcoverage\tfeatures\tcorpus\tresult\n'
for h in "${HARNESSES[@]}"; do
  log=$BUILD/fuzz-$h.log
  max_len=8192
  [[ $h == reference_json || $h == family_reference || $h == commonroad || $h == checkpoint ]] && max_len=262144
  extra=()  # the checkpoint harness has no coverage feedback (GCC): keep mutating its real seeds
  [[ $h == checkpoint ]] && extra=(-keep_seed=1)
  set +e
  t0=$(date +%s)
  "$(binary "$h")" "$CORPUS/$h" -max_total_time="$SECS" -max_len="$max_len" -timeout=20 -rss_limit_mb=3072 \
    -print_final_stats=1 -seed="${SEED:-0}" -artifact_prefix="$ART/$h-" "${extra[@]}" ${JOBS:+-jobs=$JOBS -workers=$JOBS} ${RUNS:+-runs=$RUNS} > "$log" 2>&1
  rc=$?
  secs=$(( $(date +%s) - t0 ))  # the run's own length (RUNS may end it before SECS)
  set -e
  # (|| true: a harness without coverage feedback, the checkpoint one, prints no cov/ft)
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1 || true)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*' || true)
  ft=$(grep -o 'ft: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*' || true)
  corpus=$(ls "$CORPUS/$h" | wc -l)
  result=ok
  if ((rc != 0)); then
    result="FINDING (rc $rc, see $log)"
    status=1
    # The report's first lines and the input, so that a CI log alone shows what was found.
    grep -m 8 -E 'ERROR|runtime error|SUMMARY|uncaught|Test unit written|^Base64' "$log" | sed "s/^/  $h: /" >&2 || true
  fi
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$h" "$secs" "${execs:-?}" "$(( ${execs:-0} / (secs > 0 ? secs : 1) ))" \
    "${cov:-?}" "${ft:-?}" "$corpus" "$result"
done
exit $status
