#!/usr/bin/env bash
# The main job's small end-to-end demo: install, build, check the simulator against highway-env, run the paper's
# lane-change scenario with two scripted policies, record an episode, and measure the simulator's speed.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
SRATRL=./build/apps/sratrl
mkdir -p runs/demo
echo "== highway-env parity (8 reference cases, from the recorded state and from the seed)"
$SRATRL compare-highway-env ../shared/reference/highway/case_*.json | tail -3
echo "== lane-change task, medium density: idle vs keep-right"
$SRATRL rollout --scenario lanechange --density medium --policy idle --episodes 5 --seed 0 | tail -1
$SRATRL rollout --scenario lanechange --density medium --policy keep-right --episodes 5 --seed 0 \
  --json-out runs/demo/episode.json | tail -2
echo "== simulator speed (50 cars, 10 Hz simulation, 1 Hz policy, one thread)"
$SRATRL bench sim --scenario highway-v0 --vehicles 50 --sim-hz 10 --policy-hz 1 --seconds 2 --repeats 1 | tail -1
echo "demo done: episode recording in runs/demo/episode.json"
