#!/usr/bin/env bash
# The main job's small end-to-end demo: install, build, check the simulator against highway-env, then a smoke
# reproduction of the paper (teacher on `source`, SRATRL and SAC-Lag on `lanechange`, evaluation on three
# densities, tables, figures, report.md). Ends with the report's path.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
SRATRL=./build/apps/sratrl
echo "== highway-env parity (8 reference cases, from the recorded state and from the seed)"
$SRATRL compare-highway-env ../shared/reference/highway/case_*.json | tail -1
echo "== smoke reproduction of the paper (a few minutes; --budget quick or full for the real thing)"
$SRATRL reproduce --budget smoke --out runs/demo "$@"
