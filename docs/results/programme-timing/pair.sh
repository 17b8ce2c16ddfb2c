#!/bin/bash
# Issue #16's quiet `--jobs 2` timing (session 16): two training jobs of the full programme side by side, with the
# programme's own commands (`sratrl reproduce --budget full --dry-run`) but 20,000 steps instead of 500,000 (five
# 4,000-step epochs; bench/programme_estimate.py takes each run's median epoch), nothing else on the machine.
#   [PRECISION=fp32|bf16] BIN=path/to/sratrl TEACHER=runs/teacher_s0 pair.sh ALGO_A ALGO_B    (ALGO: an --algo, or
#   "teacher" for the source-task teacher). Run in an empty folder; runs land in runs/.
# Session 16 ran: pair.sh teacher ppo-lag; pair.sh sac-lag sratrl; pair.sh egpo ft; PRECISION=bf16 pair.sh sac-lag
# sratrl; PRECISION=fp32 pair.sh sac-lag sratrl (the same-minute repeat; runs *-fp32_s0). The teacher for the guided
# methods was session 15's 1e5-step teacher (results/bf16-1e5-3seeds; the gradient step, not the teacher, sets a
# student's step time). Then:
#   sratrl reproduce --budget full --dry-run > plan-full.txt
#   cd runs && python3 ../../../../bench/programme_estimate.py ../plan-full.txt --jobs 2 --measured teacher_s0 \
#     sac-lag_s0 sac-lag-fp32_s0 sratrl_s0 sratrl-fp32_s0 ppo-lag_s0 egpo_s0 ft_s0
BIN=${BIN:-sratrl}
TEACHER=${TEACHER:-runs/teacher_s0}
one() {
  local a=$1 teacher=()
  if [[ $a == teacher ]]; then  # the source-task teacher: SAC-Lag on `source`
    rm -rf runs/teacher_s0
    env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE "$BIN" train --algo sac-lag --scenario source --density low --seed 0 \
      --steps 20000 --epoch-steps 4000 --update-after 1000 --eval-episodes 10 --out runs/teacher_s0 \
      > runs/teacher_s0.log 2>&1
    return
  fi
  [[ $a == sratrl || $a == egpo || $a == ft ]] && teacher=(--teacher "$TEACHER")
  local run=runs/${a}${PRECISION:+-$PRECISION}_s0
  rm -rf "$run"
  env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE "$BIN" train --algo "$a" --scenario lanechange --density medium \
    --seed 0 --steps 20000 --epoch-steps 4000 --update-after 1000 --eval-episodes 10 --out "$run" "${teacher[@]}" \
    --record-every 5 ${PRECISION:+--precision $PRECISION} > "$run.log" 2>&1
}
mkdir -p runs
one "$1" & one "$2" & wait
