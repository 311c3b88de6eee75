#!/usr/bin/env bash
# run_fuzz_target.sh BINARY CORPUS WORKDIR SECONDS: every seed of CORPUS, then SECONDS of
# mutation (fixed seed), new inputs into WORKDIR/new (the committed corpus is only read) and a
# crashing input into WORKDIR/ (crash-*, leak-*, timeout-*, oom-*: reproduce with BINARY FILE).
# Exit 77 (ctest: skipped) when BINARY is missing, unless TWISTMOCAP_REQUIRE_FUZZ=1 (CI).
set -euo pipefail
binary=$1 corpus=$2 work=$3 seconds=$4
if [[ ! -x $binary ]]; then
  if [[ ${TWISTMOCAP_REQUIRE_FUZZ:-0} == 1 ]]; then
    echo "FAIL: $binary is missing and TWISTMOCAP_REQUIRE_FUZZ=1: cmake --preset fuzz && cmake --build --preset fuzz" >&2
    exit 1
  fi
  echo "SKIP: $binary is not built (cmake --preset fuzz && cmake --build --preset fuzz; docs/fuzzing.md)"
  exit 77
fi
rm -rf "$work/new"
mkdir -p "$work/new"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
exec "$binary" -seed=1 -max_total_time="$seconds" -timeout=10 -rss_limit_mb=1024 -max_len=16384 \
  -print_final_stats=1 -artifact_prefix="$work/" "$work/new" "$corpus"
