#!/usr/bin/env bash
# The test command: install dependencies, build, run the whole CTest suite, the build without LibTorch, and the
# fuzz harnesses for a short time each.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j"$(nproc)"
# The layers below rl must also build and run without LibTorch (not covered by the suite above).
bash scripts/check-no-torch.sh
# Every parser of outside input under libFuzzer + ASan + UBSan, a short fixed time each (docs/reliability.md).
cmake --preset fuzz > /dev/null
cmake --build build-fuzz -j"$(nproc)" > build-fuzz.log 2>&1 || { tail -30 build-fuzz.log; exit 1; }
SEED=${SEED:-1} bash scripts/fuzz.sh "${FUZZ_SECONDS:-20}"
