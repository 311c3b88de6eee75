#!/usr/bin/env bash
# `twistmocap record` on a full disk (/dev/full: every write fails with ENOSPC) and on a path it
# cannot create: a one-line error naming the reason, exit 1, no crash, at once (before any reader
# is made). `recover` to /dev/full and `demo --record /dev/full` alike.
# usage: disk_full_test.sh <twistmocap> <domain>
set -u
BIN=$1; D=$2
fail() { echo "FAIL: $*"; exit 1; }
check() {  # <what> <expected reason> <command...>
  local what=$1 reason=$2; shift 2
  out=$(timeout 60 "$@" 2>&1 >/dev/null); rc=$?
  [ $rc -eq 1 ] || fail "$what: expected exit 1, got $rc ($out)"
  [ "$(printf '%s\n' "$out" | wc -l)" -eq 1 ] || fail "$what: expected one line on stderr, got: $out"
  grep -q "$reason" <<<"$out" || fail "$what: the reason '$reason' is not in: $out"
  echo "ok: $what -> $out"
}
check "record --out /dev/full" "No space left on device" "$BIN" record --out /dev/full --domain "$D" --duration 5
check "record --out in a missing directory" "No such file or directory" "$BIN" record --out /nonexistent-dir/s.mcap --domain "$D" --duration 5
W=$(mktemp -d); trap 'rm -rf "$W"' EXIT
printf '\x89MCAP0\r\n' >"$W/cut.mcap"
check "recover to /dev/full" "No space left on device" "$BIN" recover "$W/cut.mcap" /dev/full
check "demo --record /dev/full" "No space left on device" "$BIN" demo --record /dev/full --domain "$D" --quiet
echo "PASS: a full disk gives one clear line and exit 1"
