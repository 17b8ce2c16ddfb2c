#!/bin/bash
# The bf16 learning-outcome check (issue #16): the 3-seed comparison's SAC-Lag and SRATRL training commands
# (../main-1e5-3seeds/programme.json) with --precision bf16, each run evaluated on 100 episodes x 3 seeds per density.
# Run from the folder holding runs/teacher_s0 of that comparison; BIN is the sratrl binary. Resumable.
BIN=${BIN:-sratrl}
one() {  # algo seed
  local algo=$1 s=$2 out=runs/${1}-bf16_s$2 extra=""
  [ "$algo" = sratrl ] && extra="--teacher runs/teacher_s0 --record-every 5"
  local resume=""; [ -f $out/checkpoint.pt ] && resume="--resume"
  $BIN train --algo $algo --scenario lanechange --density medium --seed $s --steps 100000 --epoch-steps 4000 \
    --update-after 1000 --eval-episodes 10 --out $out $extra --precision bf16 $resume
  for d in low medium high; do
    [ -f $out/eval_lanechange_$d.json ] || $BIN eval --run $out --scenario lanechange --density $d --episodes 100 --seeds 0,1,2
  done
}
for s in 0 1 2; do
  one sac-lag $s &
  one sratrl $s &
  wait
done

# Session 15: SRATRL seed 4 in both precisions, two at a time (runs/sratrl-{fp32,bf16}_s4), after retraining the
# teacher with its programme command (its metrics.csv came out identical to the one of ../main-1e5-3seeds):
#   $BIN train --algo sac-lag --scenario source --density low --seed 0 --steps 100000 --epoch-steps 4000 \
#     --update-after 1000 --eval-episodes 10 --out runs/teacher_s0
seed4() {  # precision
  local out=runs/sratrl-$1_s4 resume=""
  [ -f $out/checkpoint.pt ] && resume="--resume"
  $BIN train --algo sratrl --scenario lanechange --density medium --seed 4 --steps 100000 --epoch-steps 4000 \
    --update-after 1000 --eval-episodes 10 --out $out --teacher runs/teacher_s0 --record-every 5 --precision $1 $resume
  for d in low medium high; do
    [ -f $out/eval_lanechange_$d.json ] || $BIN eval --run $out --scenario lanechange --density $d --episodes 100 --seeds 0,1,2
  done
}
[ "${SEED4:-0}" = 1 ] && { seed4 fp32 & seed4 bf16 & wait; }
