#!/usr/bin/env bash
# Copies the small files of a programme's finished runs into a docs/results folder (issue #28: "commit each finished
# run's small files as they finish"): config.toml, train.json, metrics.csv, timing.csv, actor.pt and the
# evaluations (eval_*.json, eval_ngsim.csv, bound.json); never checkpoints, episodes or logs. A training run is
# finished when its metrics.csv reaches train.json's total_steps; a scripted driver's folder holds evaluations only.
#   scripts/publish_runs.sh PROGRAMME_FOLDER DOCS_FOLDER      (both hold runs/)
set -euo pipefail
[ $# -eq 2 ] || { echo "usage: $0 PROGRAMME_FOLDER DOCS_FOLDER" >&2; exit 2; }
src=$1/runs dst=$2/runs
[ -d "$src" ] || { echo "publish_runs.sh: no runs/ in '$1'" >&2; exit 2; }
published=0
for run in "$src"/*/; do
  name=$(basename "$run")
  if [ -f "$run/train.json" ]; then
    total=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["total_steps"])' "$run/train.json")
    [ -f "$run/metrics.csv" ] && [ "$(tail -1 "$run/metrics.csv" | cut -d, -f2)" = "$total" ] || continue
  fi
  mkdir -p "$dst/$name"
  for f in config.toml train.json metrics.csv timing.csv actor.pt bound.json eval_ngsim.csv "$run"/eval_*.json; do
    f=$(basename "$f")
    if [ -f "$run/$f" ] && ! cmp -s "$run/$f" "$dst/$name/$f"; then
      cp "$run/$f" "$dst/$name/$f.tmp" && mv "$dst/$name/$f.tmp" "$dst/$name/$f"
      published=$((published + 1))
    fi
  done
done
echo "publish_runs.sh: $published files new or changed in $dst"
