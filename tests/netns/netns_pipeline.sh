#!/usr/bin/env bash
# Multi-host test: the IMU node, the fusion participant and the echo each run in their own
# network namespace ("machine"), joined by veth links to a bridge in a fourth namespace.
# Addresses exist only inside these namespaces (10.213.0.0/24); nothing is routed to the host,
# and everything is removed on exit. Discovery: fusion and echo use `subnet` (multicast on
# their veth), the IMU node uses explicit `peers` — both options proven across "machines".
#
# usage: netns_pipeline.sh <twistmocap binary> <imu vendor> <fusion vendor> <echo vendor> <domain>
# exit 0 pass, 1 fail, 77 skipped (not root / no netns support).
set -u
BIN=$1; V_IMU=$2; V_FUS=$3; V_ECHO=$4; DOMAIN=$5
[ "$(id -u)" -eq 0 ] || { echo "SKIP: needs root for ip netns"; exit 77; }
command -v ip >/dev/null || { echo "SKIP: iproute2 missing"; exit 77; }

tag="tm$$"
NS_S="${tag}s"; NS_I="${tag}i"; NS_F="${tag}f"; NS_E="${tag}e"
WORK=$(mktemp -d)
source "$(dirname "$0")/stop_children.sh"
pids=()
cleanup() {
  stop_children "${pids[@]}"
  for ns in "$NS_I" "$NS_F" "$NS_E" "$NS_S"; do ip netns del "$ns" 2>/dev/null; done
  rm -rf "$WORK"
}
trap cleanup EXIT

ip netns add "$NS_S" || { echo "SKIP: ip netns add failed"; exit 77; }
ip -n "$NS_S" link add br0 type bridge
ip -n "$NS_S" link set br0 up
ip -n "$NS_S" link set lo up
n=1
for ns in "$NS_I" "$NS_F" "$NS_E"; do
  ip netns add "$ns"
  ip -n "$ns" link set lo up
  # veth pair created inside the host namespace, one end moved into each side at once.
  ip link add "v${tag}${n}" netns "$ns" type veth peer name "p${n}" netns "$NS_S"
  ip -n "$ns" link set "v${tag}${n}" name eth1
  ip -n "$ns" addr add "10.213.0.${n}/24" dev eth1
  ip -n "$ns" link set eth1 up
  ip -n "$ns" route add 224.0.0.0/4 dev eth1
  ip -n "$NS_S" link set "p${n}" master br0
  ip -n "$NS_S" link set "p${n}" up
  n=$((n + 1))
done
IMU_ADDR=10.213.0.1; FUS_ADDR=10.213.0.2; ECHO_ADDR=10.213.0.3

# Fusion with the shipped defaults (body model, full-body sensor map), subnet discovery.
ip netns exec "$NS_F" "$BIN" fusion --dds "$V_FUS" --domain "$DOMAIN" \
  --discovery subnet --interface "$FUS_ADDR" --duration 40 >"$WORK/fusion.log" 2>&1 &
pids+=($!)
# Echo: subnet discovery; exits 0 after 40 skeletons, 1 if none within its duration.
ip netns exec "$NS_E" "$BIN" echo --dds "$V_ECHO" --domain "$DOMAIN" \
  --discovery subnet --interface "$ECHO_ADDR" --count 40 --duration 30 >"$WORK/echo.log" 2>&1 &
echo_pid=$!
pids+=($echo_pid)
# IMU node: explicit unicast peers (fusion and echo hosts), true quaternions, looping motion.
ip netns exec "$NS_I" "$BIN" imu --dds "$V_IMU" --domain "$DOMAIN" \
  --discovery peers --interface "$IMU_ADDR" --peer "$FUS_ADDR" --peer "$ECHO_ADDR" \
  --motion upper_limb --source quaternion --duration 30 >"$WORK/imu.log" 2>&1 &
pids+=($!)

wait "$echo_pid"; rc=$?
if [ $rc -ne 0 ]; then
  echo "FAIL: echo exited $rc ($V_IMU imu → $V_FUS fusion → $V_ECHO echo across namespaces)"
  for f in fusion echo imu; do echo "--- $f.log"; tail -n 20 "$WORK/$f.log"; done
  exit 1
fi
echo "PASS: $V_IMU imu → $V_FUS fusion → $V_ECHO echo across three network namespaces"
tail -n 5 "$WORK/echo.log"
exit 0
