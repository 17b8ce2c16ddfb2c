#!/usr/bin/env bash
# Whether the reproduction in OUT ended with the same tables (CSV and Markdown), figures/curves.csv and report.md
# (but its wall-time line, which names the folder and the time the jobs took, and the line naming the command that
# wrote it: `reproduce`, or `report DIR` as the last job of a Slurm chain) as the one in REFERENCE; prints what
# differs. Usage: same_report.sh REFERENCE OUT
set -u
reference=$1
out=$2
status=0
for g in "$reference"/tables/*.csv "$reference"/tables/*.md "$reference"/figures/curves.csv; do
  rel=${g#"$reference"/}
  if ! cmp -s "$g" "$out/$rel"; then
    echo "differs from the reference run: $rel"
    diff "$g" "$out/$rel" | head -10
    status=1
  fi
done
skip='^(Runs|Produced by): '
if ! diff <(grep -Ev "$skip" "$reference/report.md") <(grep -Ev "$skip" "$out/report.md") > "$out/report.diff" 2>&1; then
  echo "report.md differs from the reference run's:"
  head -20 "$out/report.diff"
  status=1
fi
exit $status
