#!/usr/bin/env bash
# expect.sh RC REGEX CMD...: runs CMD, passes when it exits with RC and its output (stdout+stderr) matches REGEX.
set -u
want_rc=$1; regex=$2; shift 2
out=$("$@" 2>&1); rc=$?
if [[ $rc -ne $want_rc ]]; then echo "exit code $rc, expected $want_rc"; echo "$out" | tail -20; exit 1; fi
if ! grep -Eq -- "$regex" <<<"$out"; then echo "output does not match /$regex/"; echo "$out" | tail -20; exit 1; fi
echo "ok: rc=$rc, matched /$regex/"
