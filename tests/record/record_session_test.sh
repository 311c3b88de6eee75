#!/usr/bin/env bash
# `twistmocap record` / `replay` / `process SESSION` / `recover` with real processes on loopback
# (docs/recording.md). One run:
#  (a) fusion (vendor F) + IMU node (vendor I) + recorder (vendor R) [+ ROS 2 topics]; the
#      independent reader (tests/ros2/mcap_summary.mjs, @mcap/core) must find every sample the
#      IMU node and every skeleton the fusion counted, decodable, in order, no sequence gap;
#  (b) `replay` of that file into a fresh fusion gives calibrated skeletons (recorded again);
#  (c) `process SESSION` equals the recorded live skeletons ≤ 1e-9 (compare_process.py reads the
#      live ones through @mcap/core, the process output as CSV);
#  (d) a recorder killed with SIGKILL leaves a file our reader and @mcap/core read up to its last
#      flush (complete=false), and `recover` makes it complete with every message kept.
# usage: record_session_test.sh <twistmocap> <domain> <imu vendor> <fusion vendor> <recorder vendor> [--ros2]
# Every step is bounded (timeout 60, waits ≤ 20–30 s): a hang fails with the logs, within ctest's limit.
# exit 0 pass, 1 fail, 77 skipped (no node / npm packages: .ci/install-npm.sh installs them).
set -u
BIN=$1; D=$2; VI=$3; VF=$4; VR=$5; ROS2=${6:-}
HERE="$(cd "$(dirname "$0")" && pwd)"
SUMMARY="$HERE/../ros2/mcap_summary.mjs"
command -v node >/dev/null || { echo "SKIP: node missing"; exit 77; }
[ -d "$HERE/../ros2/node_modules/@mcap/core" ] || { echo "SKIP: npm packages missing (run .ci/install-npm.sh)"; exit 77; }
W=$(mktemp -d)
pids=()
cleanup() { for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null; done; wait 2>/dev/null; rm -rf "$W"; }
trap cleanup EXIT
fail() { echo "FAIL: $*"; for f in "$W"/*.log; do echo "--- $f"; tail -20 "$f"; done; exit 1; }
BUS=(--domain "$D")
ROS_ARGS=(); [ "$ROS2" = --ros2 ] && ROS_ARGS=(--ros2)  # "-": no ROS 2
# Waits (≤ $2 s) until process $1 has exited; its exit status in $rc.
wait_exit() { local t=0; while kill -0 "$1" 2>/dev/null; do [ $t -ge $(( $2 * 20 )) ] && return 1; sleep 0.05; t=$((t+1)); done; wait "$1"; rc=$?; }

# --- (a) live recording -------------------------------------------------------------------
"$BIN" fusion "${BUS[@]}" --dds "$VF" "${ROS_ARGS[@]}" --duration 60 >"$W/fusion.log" 2>&1 & F=$!; pids+=($F)
"$BIN" record "${BUS[@]}" --dds "$VR" "${ROS_ARGS[@]}" --out "$W/live.mcap" --subject-id 1 --trial upper_limb \
  --notes "record_session_test" >"$W/record.log" 2>&1 & R=$!; pids+=($R)
# Fusion and recorder both read the IMU topic: the IMU node waits until both are matched, and its
# first sample is stamped 3 s ahead (--epoch-ns, as the demo does) — a writer-side match does not
# mean the best-effort readers have matched the writer yet (docs/dds.md).
epoch() { echo $(( ($(date +%s%N) / 25000000 + 120) * 25000000 )); }
timeout 60 "$BIN" imu "${BUS[@]}" --dds "$VI" --motion upper_limb --duration 12 --wait-for-readers 2 --wait-timeout 20 --epoch-ns "$(epoch)" \
  >"$W/imu.log" 2>&1 || fail "imu exited $?"
kill -TERM "$F"; wait_exit "$F" 20 || fail "fusion did not stop"
kill -TERM "$R"; wait_exit "$R" 20 || fail "recorder did not stop on SIGTERM"; [ "$rc" -eq 0 ] || fail "record exited $rc"
imu_n=$(sed -n 's/^twistmocap imu: \([0-9]*\) samples published.*/\1/p' "$W/imu.log")
sk_n=$(sed -n 's/^  subject 1: \([0-9]*\) skeletons.*/\1/p' "$W/fusion.log")
[ -n "$imu_n" ] && [ -n "$sk_n" ] || fail "no publisher counts"
timeout 60 node "$SUMMARY" "$W/live.mcap" --samples 100000 >"$W/live.json" || fail "mcap_summary.mjs refused the file"
python3 "$HERE/check_session.py" "$W/live.json" --imu "$imu_n" --skeletons "$sk_n" "${ROS_ARGS[@]}" || fail "(a) live recording"
grep -q "twistmocap/imu .*sequence gaps 0 (0 missing)" "$W/record.log" || fail "(a) the recorder counted IMU sequence gaps"

# --- (c) process SESSION = live ---------------------------------------------------------------
timeout 60 "$BIN" process "$W/live.mcap" --out "$W/process.csv" >"$W/process.log" 2>&1 || fail "process exited $?"
python3 "$HERE/compare_process.py" "$W/live.json" "$W/process.csv" --tol 1e-9 || fail "(c) process SESSION"
grep -q "max difference 0 " "$W/process.log" || grep -qE "max difference [0-9.e-]+ \(poses" "$W/process.log" || fail "(c) no self-check line"

# --- (b) replay into a live fusion ------------------------------------------------------------
D2=$((D + 1))
"$BIN" fusion --domain "$D2" --dds "$VF" --duration 60 >"$W/fusion2.log" 2>&1 & F=$!; pids+=($F)
"$BIN" record --domain "$D2" --dds "$VR" --out "$W/replayed.mcap" >"$W/record2.log" 2>&1 & R=$!; pids+=($R)
timeout 60 "$BIN" replay "$W/live.mcap" --domain "$D2" --dds "$VI" --wait-for-readers 2 --wait-timeout 20 >"$W/replay.log" 2>&1 \
  || fail "replay exited $?"
grep -q "^twistmocap replay: $imu_n samples published" "$W/replay.log" || fail "(b) replay did not publish $imu_n samples"
kill -TERM "$F"; wait_exit "$F" 20 || fail "fusion 2 did not stop"
kill -TERM "$R"; wait_exit "$R" 20 || fail "recorder 2 did not stop"
grep -qE "^  subject 1: [1-9][0-9]* skeletons .* 0 samples rejected, calibrated" "$W/fusion2.log" || fail "(b) no calibrated skeletons from the replay"
sk2=$(sed -n 's/^  subject 1: \([0-9]*\) skeletons.*/\1/p' "$W/fusion2.log")
timeout 60 node "$SUMMARY" "$W/replayed.mcap" >"$W/replayed.json" || fail "mcap_summary.mjs refused the replayed file"
# The replay's first samples may reach neither reader (a writer-side match does not prove the
# readers have matched the writer, docs/recording.md): at most the published count, no gap.
python3 "$HERE/check_session.py" "$W/replayed.json" --imu "$imu_n" --skeletons "$sk2" --at-least || fail "(b) replayed recording"

# --- (d) SIGKILL, then recover ------------------------------------------------------------------
D3=$((D + 2))
"$BIN" record --domain "$D3" --dds "$VR" --out "$W/killed.mcap" >"$W/record3.log" 2>&1 & R=$!; pids+=($R)
"$BIN" imu --domain "$D3" --dds "$VI" --motion upper_limb --duration 30 --wait-for-readers 1 --wait-timeout 20 --quiet \
  >"$W/imu3.log" 2>&1 & I=$!; pids+=($I)
# Until the recorder has flushed some 2000 samples' worth (the file grows at each flush).
t=0; until [ "$(stat -c %s "$W/killed.mcap" 2>/dev/null || echo 0)" -gt 150000 ]; do
  [ $t -ge 600 ] && fail "(d) the recording did not grow"; sleep 0.05; t=$((t+1)); done
kill -KILL "$R"; wait "$R" 2>/dev/null
kill -TERM "$I"; wait "$I" 2>/dev/null
timeout 60 node "$SUMMARY" "$W/killed.mcap" >"$W/killed.json" || fail "(d) mcap_summary.mjs refused the killed file"
python3 - "$W/killed.json" <<'PY' || fail "(d) killed file"
import json, sys
d = json.load(open(sys.argv[1]))
c = d["channels"].get("/twistmocap/imu", {})
ok = d["complete"] is False and not d["errors"] and c.get("messages", 0) > 1000 and c["decoded"] == c["messages"] \
     and all(v["gaps"] == 0 for v in c["per_key"].values())
print("killed file: complete=%s, %s IMU samples, errors %s" % (d["complete"], c.get("messages"), d["errors"][:2]))
sys.exit(0 if ok else 1)
PY
# Our reader on the cut file (process warns and goes on; its replay source is McapReader too).
timeout 60 "$BIN" replay "$W/killed.mcap" --domain "$D3" --speed 100 --quiet >"$W/replay3.log" 2>&1 || fail "(d) our reader refused the killed file"
timeout 60 "$BIN" recover "$W/killed.mcap" "$W/recovered.mcap" >"$W/recover.log" 2>&1 || fail "recover exited $?"
timeout 60 node "$SUMMARY" "$W/recovered.mcap" >"$W/recovered.json" || fail "(d) mcap_summary.mjs refused the recovered file"
python3 - "$W/killed.json" "$W/recovered.json" <<'PY' || fail "(d) recovered file"
import json, sys
k, r = (json.load(open(p)) for p in sys.argv[1:])
same = {t: c["messages"] for t, c in k["channels"].items()} == {t: c["messages"] for t, c in r["channels"].items()}
print("recovered: complete=%s, same messages per channel as the killed file: %s" % (r["complete"], same))
sys.exit(0 if r["complete"] and same and not r["errors"] else 1)
PY
echo "PASS: record ($VI imu, $VF fusion, $VR recorder$([ "$ROS2" = --ros2 ] && echo ", ROS 2")): $imu_n samples and $sk_n skeletons recorded, replayed, processed, killed and recovered"
