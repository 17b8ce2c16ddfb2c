#!/bin/bash
# The native engine's learning check (issue #29): the SAC-Lag and SRATRL training commands of
# ../cal-utd1-1e5/programme.json with --engine native, the students of that programme's own teacher (trained on
# LibTorch's engine), each run evaluated as the programme evaluates (100 episodes x seeds 0, 1, 2 per density).
# Run from a folder holding runs/teacher_s0 of ../cal-utd1-1e5 (its actor.pt is all SRATRL reads); BIN is the
# sratrl binary; JOBS runs at a time. Resumable: a finished run or evaluation is skipped.
BIN=${BIN:-sratrl}
one() {  # algo seed
  local algo=$1 s=$2 out=runs/${1}_s$2 extra=""
  [ "$algo" = sratrl ] && extra="--teacher runs/teacher_s0"
  if [ ! -f $out/actor.pt ] || [ "$(tail -1 $out/metrics.csv | cut -d, -f2)" != 100000 ]; then
    local resume=""; [ -f $out/checkpoint.pt ] && resume="--resume"
    $BIN train --algo $algo --scenario lanechange-cal --density medium --seed $s --steps 100000 --epoch-steps 4000 \
      --update-after 1000 --eval-episodes 10 --out $out $extra --record-every 5 --engine native $resume > $out.log 2>&1 || return 1
  fi
  for d in low medium high; do
    [ -f $out/eval_lanechange-cal_$d.json ] || $BIN eval --run $out --scenario lanechange-cal --density $d \
      --episodes 100 --seeds 0,1,2 --record 1 > /dev/null || return 1
  done
}
export -f one; export BIN
printf '%s\n' "sratrl 0" "sac-lag 0" "sratrl 1" "sac-lag 1" "sratrl 2" "sac-lag 2" |
  xargs -P "${JOBS:-2}" -L 1 bash -c 'one $0 $1 || echo "FAILED: $0 $1"'
