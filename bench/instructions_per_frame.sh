#!/usr/bin/env bash
# Instructions per simulation frame of a fixed workload (highway-v0, 50 cars, 10 Hz, idle ego, seeds 100..110),
# counted by valgrind's callgrind: repeatable whatever else the machine does, unlike wall-clock timings.
#   bench/instructions_per_frame.sh [path/to/sratrl]
# The default binary is a simulator-only build (build-sim/, SRATRL_WITH_TORCH=OFF): valgrind cannot run LibTorch's
# start-up code (illegal instruction).
set -euo pipefail
cd "$(dirname "$0")/.."
if [[ $# -eq 0 ]]; then
  cmake -S . -B build-sim -G Ninja -DCMAKE_BUILD_TYPE=Release -DSRATRL_WITH_TORCH=OFF -DSRATRL_BUILD_TESTS=OFF \
    -DSRATRL_BUILD_BENCH=OFF >/dev/null
  cmake --build build-sim >/dev/null
fi
bin=${1:-./build-sim/apps/sratrl}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
count() {  # episodes -> "instructions frames"
  valgrind --tool=callgrind --callgrind-out-file="$tmp/cg" "$bin" rollout --scenario highway-v0 \
    --set simulation_frequency=10 --policy idle --episodes "$1" --seed 100 >"$tmp/out" 2>/dev/null
  local ir; ir=$(callgrind_annotate "$tmp/cg" | awk '/PROGRAM TOTALS/ {gsub(",", "", $1); print $1}')
  local steps; steps=$(awk '$1 ~ /^[0-9]+$/ && NF == 9 {s += $3} END {print s}' "$tmp/out")
  echo "$ir $((steps * 10))"
}
read -r i1 f1 < <(count 1)
read -r i2 f2 < <(count 11)
echo "frames=$((f2 - f1)) instructions_per_frame=$(((i2 - i1) / (f2 - f1)))"
