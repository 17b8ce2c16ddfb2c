#!/usr/bin/env bash
# `reproduce` SIGKILLed at several moments and run again each time (it skips finished jobs and resumes the others)
# ends with the same tables, curves and report as an uninterrupted run (issue #15). Each kill takes its running jobs
# with it (PR_SET_PDEATHSIG), so trainings die mid-epoch and evaluations mid-write.
# Usage: reproduce_kill_rerun.sh SRATRL REFERENCE_DIR (an uninterrupted `reproduce --budget smoke`)
set -u
cli=$1
reference=$2
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
# Seconds after each start: early (the teacher trains), then later ones reaching the students, the evaluations and
# the report.
for delay in 4 20 12 35 25; do
  "$cli" reproduce --budget smoke --out "$dir/r" >> "$dir/log" 2>&1 &
  pid=$!
  sleep "$delay"
  if ! kill -0 "$pid" 2>/dev/null; then wait "$pid"; break; fi  # finished before the kill
  kill -9 "$pid"
  wait "$pid" 2>/dev/null
  echo "killed after ${delay} s" >> "$dir/log"
done
"$cli" reproduce --budget smoke --out "$dir/r" >> "$dir/log" 2>&1 || { echo "the last rerun failed"; tail -20 "$dir/log"; exit 1; }
kills=$(grep -c "^killed after" "$dir/log")
"$(dirname "$0")/same_report.sh" "$reference" "$dir/r" || exit 1
echo "killed ${kills} times, rerun: tables, curves and report equal the uninterrupted run's"
