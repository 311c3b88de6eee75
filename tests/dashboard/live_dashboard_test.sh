#!/usr/bin/env bash
# The dashboard on live data (issue 11): real IMU, fusion and dashboard processes on loopback in
# an isolated DDS domain, the page in headless Chromium driven by dashboard_browser_test.mjs, which
# compares what the page shows with what its own Foxglove client receives from the same server.
#
#   live_dashboard_test.sh --exe BIN --domain D [--imu-dds V] [--fusion-dds V] [--dashboard-dds V]
#                          [--subjects N] [--checks LIST] [--artifacts DIR] [--perf-seconds S]
#
# One subject walks (the simulator's walking trial, looped: every pass starts with the still
# N-pose and T-pose, so the guided calibration's poses come round every 25 s). Sensor 11 (left
# shank) is published by a second IMU process that this script stops for the stale check, the
# driver's last — the "IMU node stopping it". Before that, the gait view's figures are checked
# against the simulated walk. With --subjects N > 1 the other subjects walk too (frame-rate
# figures at N subjects); then the checks default to load,perf,screenshot.
# Exit 77 (skip) without node, the npm packages of tests/dashboard or /usr/bin/chromium.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
exe="" domain="" vi="" vf="" vd="" subjects=1 checks="" artifacts="" perf_s=10
while [ $# -gt 0 ]; do
  case "$1" in
    --exe) exe="$2"; shift 2 ;;
    --domain) domain="$2"; shift 2 ;;
    --imu-dds) vi="$2"; shift 2 ;;
    --fusion-dds) vf="$2"; shift 2 ;;
    --dashboard-dds) vd="$2"; shift 2 ;;
    --subjects) subjects="$2"; shift 2 ;;
    --checks) checks="$2"; shift 2 ;;
    --artifacts) artifacts="$2"; shift 2 ;;
    --perf-seconds) perf_s="$2"; shift 2 ;;
    *) echo "live_dashboard_test: unknown option $1" >&2; exit 2 ;;
  esac
done
[ -x "$exe" ] && [ -n "$domain" ] || { echo "usage: live_dashboard_test.sh --exe BIN --domain D ..." >&2; exit 2; }
# CI sets TWISTMOCAP_REQUIRE_BROWSER=1: there a missing browser or package is a failure, not a skip.
skip() { echo "live_dashboard_test: SKIP: $*"; [ -n "${TWISTMOCAP_REQUIRE_BROWSER:-}" ] && exit 1; exit 77; }
command -v node >/dev/null || skip "no node"
[ -d "$here/node_modules/playwright-core" ] || skip "no $here/node_modules (npm ci --prefix tests/dashboard)"
[ -x /usr/bin/chromium ] || skip "no /usr/bin/chromium (Debian package chromium)"
vi="${vi:-fastdds}" vf="${vf:-$vi}" vd="${vd:-$vf}"
if [ -z "$checks" ]; then
  if [ "$subjects" -gt 1 ]; then checks="load,perf,screenshot"; else checks="load,plot,avatar,stale,calibrate,token,perf,screenshot"; fi
fi

work="$(mktemp -d /tmp/live_dashboard_test.XXXXXX)"
[ -n "$artifacts" ] || artifacts="$work/artifacts"
rm -rf "$artifacts" && mkdir -p "$artifacts"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$p" 2>/dev/null || true
  done
  cp "$work"/*.log "$artifacts/" 2>/dev/null || true
  [ "$artifacts" = "$work/artifacts" ] || rm -rf "$work"
}
trap cleanup EXIT

bus=(--domain "$domain")
# Motion time 0 six seconds from now on a frame tick, the same for every IMU process: every
# participant has discovered the others before the first still poses (the auto-calibration's).
epoch=$(( ( $(date +%s%N) / 25000000 + 240 ) * 25000000 ))
imu() {  # imu SUBJECT LOG [extra options]
  local subject="$1" log="$2"; shift 2
  "$exe" imu --dds "$vi" "${bus[@]}" --subject "$subject" --motion walking --source quaternion --loop \
    --epoch-ns "$epoch" --quiet "$@" > "$work/$log" 2>&1 &
  pids+=($!)
}

"$exe" fusion --dds "$vf" "${bus[@]}" --quiet > "$work/fusion.log" 2>&1 &
pids+=($!)
"$exe" dashboard --dds "$vd" "${bus[@]}" --port 0 --url-file "$work/url" --record-dir "$work/sessions" \
  > "$work/dashboard.log" 2>&1 &
dashboard_pid=$!
pids+=($dashboard_pid)
imu 1 imu1.log --only-sensors 1-10 --only-sensors 12-15
imu 1 imu1_sensor11.log --only-sensors 11
shank_pid=${pids[-1]}
for s in $(seq 2 "$subjects"); do imu "$s" "imu$s.log"; done

for _ in $(seq 100); do [ -s "$work/url" ] && break; kill -0 "$dashboard_pid" 2>/dev/null || break; sleep 0.1; done
[ -s "$work/url" ] || { cat "$work/dashboard.log"; echo "live_dashboard_test: FAIL: the dashboard did not start"; exit 1; }
url="$(head -1 "$work/url")"
echo "live_dashboard_test: $subjects subject(s), imu $vi → fusion $vf → dashboard $vd, domain $domain, $url"

# The gait view's numbers on this walk: the simulator walks with a 1.1 s stride (protocols.cpp),
# so both sides must show cycles with that stride time (read from the server by our own client).
gait_probe() {
  token="${url##*#token=}" hostport="${url#http://}"
  hostport="${hostport%%/*}"
  cat > "$work/gait.mjs" <<JS
import { connectClient } from "$here/fox_client.mjs";
let last = null;
await connectClient("ws://$hostport/?token=$token", { topics: ["/twistmocap/dashboard/gait"],
  onMessage: (topic, g) => { last = g; } });
// Until both sides have 3 cycles (a slow build reaches them later), at most 40 s.
const cycles = () => (last?.subjects?.find((x) => x.subject_id === 1)?.sides ?? []).map((x) => x.cycles);
const end = Date.now() + 40000;
while (!(cycles().length === 2 && cycles().every((c) => c >= 3)) && Date.now() < end)
  await new Promise((r) => setTimeout(r, 200));
const s = last?.subjects?.find((x) => x.subject_id === 1);
const sides = (s?.sides ?? []).map((x) => ({ side: x.side, cycles: x.cycles, stride_s: x.stride_s_mean,
  cadence: x.cadence_steps_per_min, knee_peak: Math.max(...x.curves[0].mean_deg.filter((v) => v !== null)) }));
const ok = sides.length === 2 && sides.every((x) => x.cycles >= 3 && Math.abs(x.stride_s - 1.1) < 0.05);
console.log((ok ? "PASS" : "FAIL") + " gait: " + JSON.stringify(sides));
process.exit(ok ? 0 : 1);
JS
  timeout 60 node "$work/gait.mjs" > "$work/gait.out" 2>&1
}
# The page is tested on a calibrated subject: wait for the fusion's auto-calibration (the walk's
# first still N-pose and T-pose, about 10 s from now).
cat > "$work/calibrated.mjs" <<JS
import { connectClient } from "$here/fox_client.mjs";
let n = 0;
const hp = "${url#http://}".split("/")[0];
await connectClient("ws://" + hp + "/", { topics: ["/twistmocap/skeleton"],
  onMessage: (topic, k) => { if (k.calibrated) n++; } });
const end = Date.now() + 45000;
while (n < 10 && Date.now() < end) await new Promise((r) => setTimeout(r, 100));
process.exit(n >= 10 ? 0 : 1);
JS
timeout 60 node "$work/calibrated.mjs" || { echo "live_dashboard_test: FAIL: no calibrated skeleton within 45 s"; exit 1; }
gait_rc=0
set +e
timeout 280 node "$here/dashboard_browser_test.mjs" "$url" --checks "$checks" \
  --subjects "$(seq -s, 1 "$subjects")" --subject 1 --stale-sensor 1:11 --sample-period-ms 25 --stale-wait 30 \
  --procedure npose --hold-s 1 --calibrate-timeout 75 --perf-seconds "$perf_s" --server-pid "$dashboard_pid" \
  --artifacts "$artifacts" --timeout 260 > "$work/driver.out" 2>&1 &
driver=$!
# Follow the driver: after the checks that precede 'calibrate' (the page's calibration then
# depends on when the click falls in the walk: a click during the T-pose gives a calibration from
# swapped poses, which the fusion does not detect), check the gait view of the auto-calibration;
# after 'screenshot' stop the shank's IMU process for 'stale', the driver's last check.
stopped=0 gait_done=0
gait_after="" stop_after=""
for c in load plot avatar; do [[ ",$checks," == *",$c,"* ]] && gait_after="$c"; done
for c in load plot avatar calibrate token perf screenshot; do [[ ",$checks," == *",$c,"* ]] && stop_after="$c"; done
while kill -0 "$driver" 2>/dev/null; do
  if [ "$subjects" = 1 ] && [ "$gait_done" = 0 ] && grep -qE "^(PASS|FAIL) ${gait_after:-load}:" "$work/driver.out"; then
    gait_probe &  # in the background: it may wait for cycles while the driver goes on
    gait_pid=$!
    gait_done=1
  fi
  if [ "$stopped" = 0 ] && [[ ",$checks," == *",stale,"* ]] && grep -qE "^(PASS|FAIL) ${stop_after:-load}:" "$work/driver.out"; then
    kill -TERM "$shank_pid" 2>/dev/null
    echo "live_dashboard_test: stopped the IMU process of sensor 1:11 (pid $shank_pid)"
    stopped=1
  fi
  sleep 0.05
done
wait "$driver"
rc=$?
set -e
cat "$work/driver.out"
if [ "$subjects" = 1 ]; then
  if [ "$gait_done" = 1 ]; then wait "$gait_pid" || gait_rc=1; else gait_probe || gait_rc=1; fi
  cat "$work/gait.out"
  [ "$gait_rc" = 0 ] || rc=1
fi

exit $rc
