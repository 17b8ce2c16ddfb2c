#!/usr/bin/env bash
# The simulator, env and experiments layers must build and run without LibTorch (the layering rule: sim/env/
# experiments never link it). Builds that configuration into ./build-no-torch and runs a scripted episode in it.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build-no-torch -G Ninja -DCMAKE_BUILD_TYPE=Release -DSRATRL_WITH_TORCH=OFF -DSRATRL_BUILD_TESTS=OFF \
  -DSRATRL_BUILD_BENCH=OFF -DSRATRL_BUILD_PYTHON=OFF >/dev/null
cmake --build build-no-torch -j"$(nproc)"
./build-no-torch/apps/sratrl rollout --scenario lanechange --density high --policy expert --episodes 2 --seed 0
./build-no-torch/apps/sratrl rollout --scenario lanechange --latch-curve --episodes 2 --seed 0 >/dev/null
if ./build-no-torch/apps/sratrl train --steps 1 --out /tmp/sratrl-no-torch 2>/dev/null; then
  echo "check-no-torch: 'train' ran in a build without LibTorch" >&2
  exit 1
fi
echo "build without LibTorch: ok"
