#!/usr/bin/env bash
# The independent MCAP reader check: mcap_fixture_writer writes known messages of every type,
# mcap_summary.mjs (@mcap/core) reads and decodes the file, check_mcap.mjs compares.
# usage: mcap_check.sh <mcap_fixture_writer> <zstd|lz4|none> [--unclosed]
# exit 0 pass, 1 fail, 77 skipped (no node or no npm packages: .ci/install-npm.sh installs them).
set -euo pipefail
FIXTURE=$1
COMPRESSION=$2
shift 2
DIR="$(cd "$(dirname "$0")" && pwd)"
command -v node >/dev/null || { echo "SKIP: node missing (.ci/install-npm.sh installs it)"; exit 77; }
[ -d "$DIR/node_modules/@mcap/core" ] || { echo "SKIP: npm packages missing (run .ci/install-npm.sh)"; exit 77; }
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
"$FIXTURE" "$WORK/fixture.mcap" --expected "$WORK/expected.json" --compression "$COMPRESSION" "$@"
echo "fixture: $(stat -c %s "$WORK/fixture.mcap") bytes"
node "$DIR/mcap_summary.mjs" "$WORK/fixture.mcap" --samples 2 > "$WORK/summary.json"
node "$DIR/check_mcap.mjs" "$WORK/expected.json" "$WORK/summary.json"
