#!/usr/bin/env bash
# Installs every Debian 12 package the build, the tests and the benchmarks need. Idempotent; run as root.
set -euo pipefail
PACKAGES=(
  build-essential cmake ninja-build pkg-config git ca-certificates
  libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev nlohmann-json3-dev libtomlplusplus-dev libfmt-dev libtbb-dev libsleef-dev
  # LibTorch for the learning layer; OpenBLAS (OpenMP build) so it does not fall back to the reference BLAS.
  libtorch-dev libopenblas0-openmp
  # oneDNN (the version LibTorch links) for the native engine's primitives.
  libdnnl-dev
  # minizip checks the CRC-32 of each record of a checkpoint (LibTorch's zip reader does not).
  libminizip-dev zlib1g-dev
  # Figures of `sratrl report`.
  python3 python3-matplotlib
  # The real highway-env (../shared/vendor) beside ours in the family oracle test, and its reference recorder.
  python3-pygame python3-pandas libblas3
  # Scene drawing (render(), videos) and the Python package with its tests; python3-torch for load_policy.
  # pugixml reads the CommonRoad XML of the NGSIM replay.
  libcairo2-dev libpugixml-dev ffmpeg python3-dev pybind11-dev python3-numpy python3-pytest python3-torch
  # The HTML viewer is tested in a real headless browser.
  chromium
  # libFuzzer harnesses under ASan + UBSan (the fuzz preset; llvm-16 for symbolized reports).
  clang-16 libclang-rt-16-dev llvm-16
  # A single-node Slurm cluster for the test of `reproduce --emit-slurm` (tests/cli/slurm_run.sh).
  slurm-wlm munge
)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
echo "dependencies ready (${#PACKAGES[@]} packages)"
