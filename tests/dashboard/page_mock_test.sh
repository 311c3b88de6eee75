#!/usr/bin/env bash
# The page's UI test without DDS: mock_server.mjs (synthetic subjects, the dashboard contract's
# server side) on a free port serves the built app; dashboard_browser_test.mjs drives headless
# Chromium against it and compares the page with what the mock published (read by its own
# client). Stops everything it started.
#
#   page_mock_test.sh [--static DIR | --app SRC_DIR] [--subjects N] [--artifacts DIR]
#                     [--fault LIST] [-- DRIVER_OPTIONS...]
#     --static DIR   an already built bundle (index.html, app.js, app.css)
#     --app SRC      the app's sources (default: src/web/app of this repo), built into a temp dir
#                    with `node SRC/build.mjs --out DIR` (needs `npm ci --prefix SRC` done)
#     --fault LIST   mock_server.mjs faults (plot, avatar, token): the test then passes only if the
#                    driver fails exactly those checks (shows that they can fail)
# Exit 77 (skip) when node, the npm packages of tests/dashboard or /usr/bin/chromium are missing.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
static="" app="$repo/src/web/app" subjects=2 artifacts="" faults="" driver_args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --static) static="$2"; shift 2 ;;
    --app) app="$2"; shift 2 ;;
    --subjects) subjects="$2"; shift 2 ;;
    --artifacts) artifacts="$2"; shift 2 ;;
    --fault) faults="$2"; shift 2 ;;
    --) shift; driver_args=("$@"); break ;;
    *) echo "page_mock_test: unknown option $1" >&2; exit 2 ;;
  esac
done

skip() { echo "page_mock_test: SKIP: $*"; exit 77; }
command -v node >/dev/null || skip "no node"
[ -d "$here/node_modules/playwright-core" ] || skip "no $here/node_modules (npm ci --prefix tests/dashboard)"
[ -x /usr/bin/chromium ] || skip "no /usr/bin/chromium (Debian package chromium)"

work="$(mktemp -d /tmp/page_mock_test.XXXXXX)"
[ -n "$artifacts" ] || artifacts="$work/artifacts"
mkdir -p "$artifacts"
mock_pid=""
cleanup() {
  if [ -n "$mock_pid" ] && kill -0 "$mock_pid" 2>/dev/null; then
    kill "$mock_pid" 2>/dev/null || true
    for _ in $(seq 50); do kill -0 "$mock_pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$mock_pid" 2>/dev/null || true
  fi
  cp "$work/mock.log" "$artifacts/mock.log" 2>/dev/null || true
  [ "$artifacts" = "$work/artifacts" ] || rm -rf "$work"
}
trap cleanup EXIT

if [ -z "$static" ]; then
  [ -f "$app/build.mjs" ] || skip "no $app/build.mjs"
  [ -d "$app/node_modules" ] || skip "no $app/node_modules (npm ci --prefix $app)"
  static="$work/app"
  timeout 120 node "$app/build.mjs" --out "$static" > "$work/build.log" 2>&1 || {
    cat "$work/build.log"; echo "page_mock_test: FAIL: the app did not build"; exit 1; }
fi
[ -f "$static/index.html" ] || { echo "page_mock_test: FAIL: no $static/index.html"; exit 1; }

# The stale check, the driver's last, needs a sensor that stops when the driver gets to it:
# the mock stops it on SIGUSR1, sent once the driver has reported the check before 'stale'.
# Against the mock it checks the panel's logic (the row turns stale, after the sensor's last
# sample, sensorStaleAt set) and reports the latency; the issue's 100 ms bound is judged by the
# live test (a mock + browser on a loaded 2-core CI host is no place for a timing bound), so
# here the bound only catches a page that takes seconds.
stale_subject=1 stale_sensor=11 stale_limit_ms=2000
node "$here/mock_server.mjs" --port 0 --static "$static" --subjects "$subjects" \
  --stop-sensor "$stale_subject:$stale_sensor" ${faults:+--fault "$faults"} > "$work/mock.log" 2>&1 &
mock_pid=$!
url=""
for _ in $(seq 100); do
  url="$(sed -n 's/^dashboard: //p' "$work/mock.log" | head -1)"
  [ -n "$url" ] && break
  kill -0 "$mock_pid" 2>/dev/null || break
  sleep 0.1
done
[ -n "$url" ] || { cat "$work/mock.log"; echo "page_mock_test: FAIL: the mock server did not start"; exit 1; }
echo "page_mock_test: mock at $url ($subjects subjects), app $static"

subject_list="$(seq -s, 1 "$subjects")"
checks="load,plot,avatar,calibrate,token,perf,screenshot,stale"
for ((i = 0; i < ${#driver_args[@]}; i++)); do
  [ "${driver_args[$i]}" = "--checks" ] && checks="${driver_args[$((i + 1))]:-$checks}"
done
set +e
timeout 150 node "$here/dashboard_browser_test.mjs" "$url" --checks "$checks" \
  --subjects "$subject_list" --subject 1 --stale-sensor "$stale_subject:$stale_sensor" --stale-wait 30 \
  --stale-limit-ms "$stale_limit_ms" \
  --procedure npose --hold-s 1 --perf-seconds 5 --server-pid "$mock_pid" --artifacts "$artifacts" --timeout 120 \
  "${driver_args[@]}" > "$work/driver.out" 2>&1 &
driver=$!
# Stop the sensor once the check that runs before 'stale' (the driver's last) has reported.
before_stale="load"
for c in plot avatar calibrate token perf screenshot; do [[ ",$checks," == *",$c,"* ]] && before_stale="$c"; done
stopped=0
while kill -0 "$driver" 2>/dev/null; do
  if [ "$stopped" = 0 ] && [[ ",$checks," == *",stale,"* ]] && grep -qE "^(PASS|FAIL) $before_stale:" "$work/driver.out"; then
    kill -USR1 "$mock_pid" 2>/dev/null
    stopped=1
  fi
  sleep 0.05
done
wait "$driver"
rc=$?
set -e
cat "$work/driver.out"
echo "page_mock_test: driver exit $rc, artefacts in $artifacts"
if [ -n "$faults" ]; then
  # With faults the driver must fail, and fail exactly the faulted checks.
  failed="$(node -e 'const s=require(process.argv[1]);console.log([...s.failed].sort().join(","))' "$artifacts/summary.json" 2>/dev/null || echo "?")"
  want="$(echo "$faults" | tr , '\n' | sort | paste -sd,)"
  if [ "$rc" -ne 0 ] && [ "$failed" = "$want" ]; then
    echo "page_mock_test: faults $want detected: the driver failed exactly $failed"
    exit 0
  fi
  echo "page_mock_test: FAIL: faults $want, the driver failed [$failed] (exit $rc)"
  exit 1
fi
exit "$rc"
