#!/usr/bin/env bash
# The test command: install dependencies, build, run the whole CTest suite, then the build without LibTorch.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j"$(nproc)"
# The layers below rl must also build and run without LibTorch (not covered by the suite above).
bash scripts/check-no-torch.sh
