#!/usr/bin/env bash
# data_loss.sh SRATRL WORKDIR: issue #41's data-loss and crash classes at the command line. Each case feeds the bad
# input, asserts the exit status and the message, and that what was there before is unchanged (byte for byte).
set -uo pipefail
B=$1; W=$2
rm -rf "$W" && mkdir -p "$W" || exit 1
fail() { echo "FAIL: $*"; exit 1; }
# refused RC REGEX CMD...: CMD exits with RC and its output matches REGEX.
refused() {
  local rc=$1 regex=$2; shift 2
  local out; out=$("$@" 2>&1); local got=$?
  [[ $got -eq $rc ]] || fail "exit $got (expected $rc): $* :: $(tail -3 <<<"$out")"
  grep -Eq -- "$regex" <<<"$out" || fail "no /$regex/ in: $(tail -3 <<<"$out")"
}
digest() { (cd "$1" && find . -type f ! -name .lock -print0 | sort -z | xargs -0 sha256sum); }

# (a) An output path that is not a regular file: refused by name, left as it was; a link is written through.
mkfifo "$W/fifo"; mkdir "$W/folder.json"
refused 2 "'$W/fifo'.*a FIFO" "$B" rollout --policy idle --episodes 1 --json-out "$W/fifo"
[[ -p "$W/fifo" ]] || fail "the FIFO was replaced"
refused 2 "a folder" "$B" rollout --policy idle --episodes 1 --json-out "$W/folder.json"
[[ -d "$W/folder.json" ]] || fail "the folder was replaced"
refused 2 "'/dev/null'.*a device" "$B" rollout --policy idle --episodes 1 --json-out /dev/null
[[ -c /dev/null ]] || fail "/dev/null is no longer a device"
ln -s real.json "$W/link.json"
"$B" rollout --policy idle --episodes 1 --json-out "$W/link.json" >/dev/null || fail "writing through a link failed"
[[ -L "$W/link.json" && -s "$W/real.json" ]] || fail "the link was not written through"

# Crashes of the last probe: a video path that is a folder; a trace into a folder or a missing folder.
mkdir "$W/video.mp4"
refused 2 "'$W/video.mp4'.*a folder" "$B" render "$W/real.json" --out "$W/video.mp4"
if "$B" --help 2>&1 | grep -q "^  train "; then  # (train, eval and bench sac exist only with LibTorch)
  small=(--hidden 8 --batch 4 --seconds 0.01 --repeats 1 --engine torch)
  refused 2 "'$W/folder.json'.*a folder" "$B" bench sac "${small[@]}" --trace "$W/folder.json"
  "$B" bench sac "${small[@]}" --trace "$W/new/trace.json" >/dev/null || fail "bench sac --trace into a new folder"
  [[ -s "$W/new/trace.json" ]] || fail "no trace written"

  # (b) --resume of a finished run without checkpoint.pt (every published run) is refused; nothing changes.
  tiny=(--steps 20 --epoch-steps 10 --update-after 5 --eval-episodes 0 --seed 3)
  "$B" train "${tiny[@]}" --out "$W/run" >/dev/null || fail "the tiny training failed"
  rm "$W/run/checkpoint.pt"
  before=$(digest "$W/run")
  refused 2 "no checkpoint.pt but holds actor.pt: it is a finished" "$B" train "${tiny[@]}" --out "$W/run" --resume
  [[ "$(digest "$W/run")" == "$before" ]] || fail "--resume changed a finished run"

  # (c) A casual evaluation does not replace the run's recorded one; the same protocol or --replace does.
  "$B" eval --run "$W/run" --density low --episodes 3 --seeds 0,1 >/dev/null || fail "the recorded evaluation failed"
  recorded=$(sha256sum < "$W/run/eval_lanechange_low.json")
  refused 2 "holds the run's recorded evaluation.*episodes_per_seed 3 -> 2" \
    "$B" eval --run "$W/run" --density low --episodes 2 --seeds 0,1
  [[ "$(sha256sum < "$W/run/eval_lanechange_low.json")" == "$recorded" ]] || fail "the recorded evaluation changed"
  "$B" eval --run "$W/run" --density low --episodes 3 --seeds 0,1 >/dev/null || fail "the same protocol was refused"
  [[ "$(sha256sum < "$W/run/eval_lanechange_low.json")" == "$recorded" ]] || fail "the same protocol differs"
  "$B" eval --run "$W/run" --density low --episodes 2 --seeds 0 --out "$W/casual" >/dev/null || fail "--out refused"
  # ... and a report whose cells mix protocols says so.
  mkdir -p "$W/prog/runs" && cp -r "$W/run" "$W/prog/runs/sac-lag_s3" && cp -r "$W/run" "$W/prog/runs/sac-lag_s4"
  "$B" eval --run "$W/prog/runs/sac-lag_s4" --density low --episodes 2 --seeds 0 --replace >/dev/null \
    || fail "--replace was refused"
  "$B" report "$W/prog" >/dev/null 2>&1 || fail "the report failed"
  line=$(grep "differ in protocol" "$W/prog/report.md") || fail "report.md does not say that its cells mix protocols"
  grep -q "3 episodes x seeds \[0,1\]" <<<"$line" && grep -q "2 episodes x seeds \[0\], greedy (sac-lag_s4 low)" <<<"$line" \
    || fail "the protocol line does not name both protocols: $line"
fi

# compare-highway-env: a file that could not be read is not reported as a match on the documented last line.
out=$("$B" compare-highway-env "$W/real.json" 2>/dev/null); rc=$?
[[ $rc -eq 2 && "$(tail -1 <<<"$out")" == "max_abs_diff=nan" ]] || fail "compare's last line after a bad file: $out"
echo "data-loss cases: all refused, nothing changed"
