#!/usr/bin/env bash
# `reproduce` killed with SIGKILL takes its running jobs with it (issue #15: they used to train on as orphans).
# Usage: reproduce_children_die.sh SRATRL
set -u
cli=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
"$cli" reproduce --budget smoke --jobs 2 --out "$dir/r" > "$dir/log" 2>&1 &
parent=$!
for _ in $(seq 600); do
  children=$(pgrep -P "$parent")
  [[ -n $children ]] && break
  sleep 0.05
done
[[ -n $children ]] || { echo "reproduce started no job"; cat "$dir/log"; exit 1; }
kill -9 "$parent"
wait "$parent" 2>/dev/null
sleep 1
for c in $children; do
  # Alive and not a zombie (a container's PID 1 may not reap): an orphan.
  state=$(awk '{print $3}' "/proc/$c/stat" 2>/dev/null)
  if [[ -n $state && $state != Z ]]; then
    echo "job $c still runs after its reproduce was killed"
    kill -9 "$c"
    exit 1
  fi
done
echo "jobs died with reproduce: $(echo $children | wc -w)"
