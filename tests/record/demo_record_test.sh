#!/usr/bin/env bash
# `twistmocap demo --record SESSION` (the live demo recorded in one command), then
# `process SESSION` must give the live skeletons ≤ 1e-9 (compare_process.py, through @mcap/core).
# The demo's own fusion log gives the skeletons it published; every one must be in the file, and
# every sensor's samples from sequence 0 on without a gap.
# usage: demo_record_test.sh <twistmocap> <domain> <vendor> [<fusion vendor>]
# exit 0 pass, 1 fail, 77 skipped (no node / npm packages).
set -u
BIN=$1; D=$2; V=$3; VF=${4:-$3}
HERE="$(cd "$(dirname "$0")" && pwd)"
SUMMARY="$HERE/../ros2/mcap_summary.mjs"
command -v node >/dev/null || { echo "SKIP: node missing"; exit 77; }
[ -d "$HERE/../ros2/node_modules/@mcap/core" ] || { echo "SKIP: npm packages missing (run .ci/install-npm.sh)"; exit 77; }
W=$(mktemp -d); trap 'rm -rf "$W"' EXIT
fail() { echo "FAIL: $*"; tail -30 "$W/demo.log"; exit 1; }
"$BIN" demo --quiet --motion upper_limb --source quaternion --domain "$D" --dds "$V" --fusion-dds "$VF" \
  --record "$W/demo.mcap" >"$W/demo.log" 2>&1 || fail "demo exited $?"
grep -q "^== Recorded to $W/demo.mcap ==" "$W/demo.log" || fail "no recording summary"
logs=$(sed -n 's/^  logs: //p' "$W/demo.log")
sk_n=$(sed -n 's/^  subject 1: \([0-9]*\) skeletons.*/\1/p' "$logs/fusion.log")
imu_n=$(sed -n 's/^  twistmocap\/imu  *received *\([0-9]*\) .*/\1/p' "$W/demo.log")
rm -rf "$logs"
[ -n "$sk_n" ] && [ -n "$imu_n" ] || fail "no counts (fusion log: $logs)"
node "$SUMMARY" "$W/demo.mcap" --samples 100000 >"$W/demo.json" || fail "mcap_summary.mjs refused the file"
python3 "$HERE/check_session.py" "$W/demo.json" --imu "$imu_n" --skeletons "$sk_n" || fail "the demo's recording"
python3 - "$W/demo.json" <<'PY' || fail "IMU samples missing at the start or the end"
import json, sys
pk = json.load(open(sys.argv[1]))["channels"]["/twistmocap/imu"]["per_key"]
firsts = {v["first"] for v in pk.values()}; lasts = {v["last"] for v in pk.values()}
print("IMU: %d sensors, first sequence %s, last %s" % (len(pk), firsts, lasts))
sys.exit(0 if len(pk) == 15 and firsts == {0} and len(lasts) == 1 else 1)
PY
"$BIN" process "$W/demo.mcap" --out "$W/process.csv" >"$W/process.log" 2>&1 || fail "process exited $?"
cat "$W/process.log"
python3 "$HERE/compare_process.py" "$W/demo.json" "$W/process.csv" --tol 1e-9 --min-frames 200 || fail "process SESSION"
echo "PASS: demo --record ($V, fusion $VF): $imu_n samples, $sk_n skeletons; process SESSION = live"
