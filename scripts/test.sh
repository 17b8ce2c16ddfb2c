#!/usr/bin/env bash
# The test command: install dependencies, build, run the whole CTest suite, the build without LibTorch (also under
# ASan + UBSan and under TSan), and the fuzz harnesses (the checkpoint loaders' too) for a short time each.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j"$(nproc)"
# The layers below rl must also build and run without LibTorch (not covered by the suite above).
bash scripts/check-no-torch.sh
# The suite without LibTorch under ASan + UBSan and under TSan (the batched env's workers). The whole suite under
# ASan + UBSan (preset asan-ubsan, LibTorch included) takes hours on 2 cores: run locally (docs/reliability.md).
for preset in asan-ubsan-no-torch tsan; do
  cmake --preset "$preset" > /dev/null
  cmake --build --preset "$preset" -j"$(nproc)" > "build-$preset.log" 2>&1 || { tail -30 "build-$preset.log"; exit 1; }
  ctest --preset "$preset" --output-on-failure -j"$(nproc)"
done
# Every parser of outside input under libFuzzer + ASan + UBSan, a short fixed time each (docs/reliability.md).
cmake --preset fuzz > /dev/null
cmake --build build-fuzz -j"$(nproc)" > build-fuzz.log 2>&1 || { tail -30 build-fuzz.log; exit 1; }
cmake --preset fuzz-torch > /dev/null  # the checkpoint loaders (GCC: LibTorch's headers and clang, fuzz/CMakeLists.txt)
cmake --build --preset fuzz-torch -j"$(nproc)" > build-fuzz-torch.log 2>&1 || { tail -30 build-fuzz-torch.log; exit 1; }
SEED=${SEED:-1} bash scripts/fuzz.sh "${FUZZ_SECONDS:-20}"
