#!/usr/bin/env bash
# Trains one short run of every method with two sratrl binaries and compares their files byte for byte: the proof
# that a refactor (or a new engine) changes no result. Usage:
#   scripts/compare_binaries.sh OLD_BINARY NEW_BINARY [WORK_DIR]
# Every run: lanechange-cal, medium density, seed 3, 3 epochs of 1000 steps, hidden 64, updates from step 500
# (20 gradient steps per 100 env steps), 2 evaluation episodes per epoch; SRATRL, EGPO-D and FT learn from a
# SAC teacher trained on `source` by OLD_BINARY. Compared: metrics.csv (the columns both have), episodes.csv,
# actor.pt and a recorded training episode. Not compared: train.json (version, command), timing.csv (wall times) and checkpoint.pt (LibTorch
# names its nested archives by memory address, so two runs of one binary differ there). Exit 1 on any difference.
set -euo pipefail
old=$(realpath "$1")
new=$(realpath "$2")
work=${3:-$(mktemp -d)}
mkdir -p "$work"
common=(--density medium --seed 3 --steps 3000 --epoch-steps 1000 --update-after 500 --update-every 100
        --updates-per-phase 20 --eval-episodes 2 --hidden 64 --record-every 1)
rm -rf "$work/teacher"
"$old" train --algo sac --scenario source "${common[@]}" --out "$work/teacher" > /dev/null
# metrics.csv: every column both files have, cell for cell as text (a column one binary adds is not a difference;
# it is listed once).
same_columns() {
  python3 - "$1" "$2" <<'PY'
import csv, sys
a, b = (list(csv.DictReader(open(f))) for f in sys.argv[1:3])
common = [k for k in (a[0] if a else {}) if k in (b[0] if b else {})]
extra = sorted(set(b[0] if b else {}) ^ set(a[0] if a else {}))
if extra:
    print("  (columns in one file only: " + ", ".join(extra) + ")", file=sys.stderr)
sys.exit(0 if len(a) == len(b) and all(x[k] == y[k] for x, y in zip(a, b) for k in common) else 1)
PY
}
specs=("sac-lag" "sac" "sratrl" "sratrl --no-ci --no-rs" "egpo" "ft" "ppo-lag" "ppo-lag --lagrangian pid"
       "sac-lag --lagrange episode" "sac-lag --cost-horizon bootstrap --cost-estimate student"
       "sratrl --parallel-critics --clip-targets --no-rho-cost")
# When both binaries have the engine option (issue #29): each of the above on LibTorch's (the default engine
# changed to native), and the native engine's runs too; ONLY=native compares just those.
if [[ $("$old" train --help) == *--engine* ]]; then
  for k in "${!specs[@]}"; do [[ ${specs[k]} == ppo-lag* ]] || specs[k]+=" --engine torch"; done
  native=("sac-lag --engine native" "sac --engine native" "sratrl --engine native" "egpo --engine native"
          "ft --engine native" "sac-lag --engine native --precision bf16")
  [[ ${ONLY:-} == native ]] && specs=()
  specs+=("${native[@]}")
fi
status=0
for spec in "${specs[@]}"; do
  read -r -a args <<< "$spec"
  name=$(echo "$spec" | tr -c 'a-z0-9\n' '_')
  teacher=()
  case ${args[0]} in sratrl|egpo|ft) teacher=(--teacher "$work/teacher") ;; esac
  for side in old new; do
    bin=$old
    [[ $side == new ]] && bin=$new
    rm -rf "$work/$name.$side"
    "$bin" train --algo "${args[@]}" --scenario lanechange-cal "${common[@]}" "${teacher[@]}" --out "$work/$name.$side" > /dev/null
  done
  same=1
  if ! same_columns "$work/$name.old/metrics.csv" "$work/$name.new/metrics.csv"; then
    echo "DIFFERENT: $spec: metrics.csv"
    status=1
    same=0
  fi
  for f in episodes.csv actor.pt train_episodes/epoch_1.json; do
    if [[ -e "$work/$name.old/$f" || -e "$work/$name.new/$f" ]] && ! cmp -s "$work/$name.old/$f" "$work/$name.new/$f"; then
      echo "DIFFERENT: $spec: $f"
      status=1
      same=0
    fi
  done
  [[ $same == 1 ]] && echo "identical: $spec"
done
exit $status
