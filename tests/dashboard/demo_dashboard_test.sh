#!/usr/bin/env bash
# `twistmocap demo --dashboard`: the demo's processes plus the dashboard; its link is printed, the
# page and a Foxglove client get calibrated skeletons of subject 1 while the motion repeats, and
# Ctrl-C (SIGINT) ends the demo with every child process gone.
#   demo_dashboard_test.sh BIN PORT DOMAIN
set -euo pipefail
exe="$1" port="$2" domain="$3"
here="$(cd "$(dirname "$0")" && pwd)"
command -v node >/dev/null || { echo "SKIP: no node"; exit 77; }
[ -d "$here/node_modules/ws" ] || { echo "SKIP: no $here/node_modules"; exit 77; }
work="$(mktemp -d /tmp/demo_dashboard_test.XXXXXX)"
demo_pid=""
cleanup() {
  [ -n "$demo_pid" ] && kill -KILL "$demo_pid" 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT
fail() { echo "demo_dashboard_test: FAIL: $*"; cat "$work/demo.log"; exit 1; }

"$exe" demo --dashboard --dashboard-port "$port" --domain "$domain" --motion still --source quaternion --quiet \
  > "$work/demo.log" 2>&1 &
demo_pid=$!
url=""
for _ in $(seq 200); do
  url="$(grep -oE 'http://127\.0\.0\.1:[0-9]+/#token=[0-9a-f]+' "$work/demo.log" | head -1 || true)"
  [ -n "$url" ] && break
  kill -0 "$demo_pid" 2>/dev/null || fail "the demo ended before printing the dashboard's link"
  sleep 0.1
done
[ -n "$url" ] || fail "no dashboard link printed"
case "$url" in "http://127.0.0.1:$port/#token="*) ;; *) fail "link $url is not on port $port" ;; esac
page="$(curl -s -D - "http://127.0.0.1:$port/")"
grep -q "200 OK" <<<"$page" || fail "GET / is not 200"
grep -qi "Content-Security-Policy: default-src 'self'" <<<"$page" || fail "no CSP on the page"
token="${url##*#token=}"
cat > "$work/probe.mjs" <<JS
import { connectClient } from "$here/fox_client.mjs";
let calibrated = 0, frames = 0;
const c = await connectClient("ws://127.0.0.1:$port/?token=$token", { topics: ["/twistmocap/skeleton"],
  onMessage: (topic, k) => { frames++; if (k.subject_id === 1 && k.calibrated) calibrated++; } });
const end = Date.now() + 40000;
while (calibrated < 40 && Date.now() < end) await new Promise((r) => setTimeout(r, 100));
console.log(JSON.stringify({ frames, calibrated }));
process.exit(calibrated >= 40 ? 0 : 1);
JS
timeout 60 node "$work/probe.mjs" > "$work/probe.out" 2>&1 || { cat "$work/probe.out"; fail "no calibrated skeletons through the dashboard"; }
echo "demo_dashboard_test: through the dashboard: $(cat "$work/probe.out")"
children="$(pgrep -P "$demo_pid" | tr '\n' ' ')"
[ -n "$children" ] || fail "the demo has no child processes"
kill -INT "$demo_pid"
for _ in $(seq 200); do kill -0 "$demo_pid" 2>/dev/null || break; sleep 0.1; done
kill -0 "$demo_pid" 2>/dev/null && fail "the demo did not end within 20 s of SIGINT"
wait "$demo_pid" || true
demo_pid=""
for c in $children; do kill -0 "$c" 2>/dev/null && fail "child $c still runs after the demo ended"; done
grep -q "== Latency" "$work/demo.log" || fail "the demo did not print its summary after Ctrl-C"
echo "demo_dashboard_test: PASS (children $children ended with the demo)"
