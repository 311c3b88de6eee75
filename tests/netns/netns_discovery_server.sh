#!/usr/bin/env bash
# Discovery-server test (docs/scale-out.md): a network without multicast. `twistmocap
# discovery-server`, the IMU node, the fusion and the echo each run in their own network
# namespace on a bridge in a fifth; the namespaces have no multicast route (and no IPv6, so
# the kernel sends no multicast of its own either). All three use --discovery server. Pass: the
# echo gets 40 skeletons, and a capture on the bridge saw no IPv4 multicast packet sent and no
# IGMP membership report from our hosts (no socket even joined a group: it caught Fast DDS
# clients joining 239.255.0.1 before their unicast locators were made explicit).
# Mode `two`: two servers (ids 0 and 1, told of each other); the IMU node knows only server 0,
# the fusion and the echo only server 1 — skeletons arrive only if the servers relay to each
# other (redundancy / one server per ward).
# Also checked first: `--dds cyclone --discovery server` is a usage error naming the alternative.
# Addresses exist only inside these namespaces (10.215.0.0/24); everything is removed on exit.
#
# usage: netns_discovery_server.sh <twistmocap binary> <domain> [one|two]
# exit 0 pass, 1 fail, 77 skipped (not root / no netns support).
set -u
BIN=$1; DOMAIN=$2; MODE=${3:-one}

# Cyclone 0.10 has no discovery server: exit 2 with a pointer to --discovery peers.
msg=$("$BIN" fusion --dds cyclone --domain "$DOMAIN" --discovery server --discovery-server 10.215.0.1:11811 \
  --duration 1 2>&1); rc=$?
if [ $rc -ne 2 ] || ! grep -q "discovery 'peers'" <<<"$msg"; then
  echo "FAIL: --dds cyclone --discovery server: exit $rc, '$msg' (want exit 2 naming discovery 'peers')"; exit 1
fi
echo "ok: cyclone + server discovery is a usage error: $msg"

[ "$(id -u)" -eq 0 ] || { echo "SKIP: needs root for ip netns"; exit 77; }
command -v ip >/dev/null || { echo "SKIP: iproute2 missing"; exit 77; }
command -v tcpdump >/dev/null || { echo "SKIP: tcpdump missing (the no-multicast proof)"; exit 77; }

tag="td$$"
NS_S="${tag}s"; NS_D="${tag}d"; NS_I="${tag}i"; NS_F="${tag}f"; NS_E="${tag}e"
WORK=$(mktemp -d)
source "$(dirname "$0")/stop_children.sh"
pids=()
capture_pid=""
cleanup() {
  stop_children "${pids[@]}"
  [ -n "$capture_pid" ] && stop_children "$capture_pid"
  for ns in "$NS_D" "$NS_I" "$NS_F" "$NS_E" "$NS_S"; do ip netns del "$ns" 2>/dev/null; done
  rm -rf "$WORK"
}
trap cleanup EXIT

ip netns add "$NS_S" || { echo "SKIP: ip netns add failed"; exit 77; }
ip -n "$NS_S" link add br0 type bridge mcast_snooping 0
ip netns exec "$NS_S" sysctl -qw net.ipv6.conf.br0.disable_ipv6=1
ip -n "$NS_S" link set br0 up
ip -n "$NS_S" link set lo up
n=1
for ns in "$NS_D" "$NS_I" "$NS_F" "$NS_E"; do
  ip netns add "$ns"
  ip -n "$ns" link set lo up
  ip link add "v${tag}${n}" netns "$ns" type veth peer name "p${n}" netns "$NS_S"
  ip -n "$ns" link set "v${tag}${n}" name eth1
  ip netns exec "$ns" sysctl -qw net.ipv6.conf.eth1.disable_ipv6=1
  ip -n "$ns" addr add "10.215.0.${n}/24" dev eth1
  ip -n "$ns" link set eth1 up
  ip netns exec "$NS_S" sysctl -qw "net.ipv6.conf.p${n}.disable_ipv6=1"
  ip -n "$NS_S" link set "p${n}" master br0
  ip -n "$NS_S" link set "p${n}" up
  # Deliberately no 224.0.0.0/4 route and no default route: multicast cannot leave.
  if ip -n "$ns" route get 239.255.0.1 >/dev/null 2>&1; then echo "FAIL: $ns has a multicast route"; exit 1; fi
  n=$((n + 1))
done
DS_ADDR=10.215.0.1; IMU_ADDR=10.215.0.2; FUS_ADDR=10.215.0.3; ECHO_ADDR=10.215.0.4
SERVER="$DS_ADDR:11811"; SERVER1="$DS_ADDR:11812"

# Every IPv4 multicast packet on the bridge (the switch of this network) is counted.
ip netns exec "$NS_S" tcpdump -i br0 -n -U -w "$WORK/multicast.pcap" 'ip multicast' >"$WORK/tcpdump.log" 2>&1 &
capture_pid=$!
for _ in $(seq 50); do grep -q "listening on" "$WORK/tcpdump.log" && break; sleep 0.1; done

start_ns=$(date +%s%N)
common=(--dds fastdds --domain "$DOMAIN" --discovery server)
if [ "$MODE" = two ]; then
  for id in 0 1; do
    listen=$SERVER; [ $id -eq 1 ] && listen=$SERVER1
    ip netns exec "$NS_D" "$BIN" discovery-server --listen "$listen" --id $id --discovery-server "$SERVER" \
      --discovery-server "$SERVER1" --domain "$DOMAIN" --duration 60 >>"$WORK/server.log" 2>&1 &
    pids+=($!)
  done
  imu_servers=(--discovery-server "$SERVER")
  other_servers=(--discovery-server "" --discovery-server "$SERVER1")
else
  ip netns exec "$NS_D" "$BIN" discovery-server --listen "$SERVER" --domain "$DOMAIN" --duration 60 \
    >"$WORK/server.log" 2>&1 &
  pids+=($!)
  imu_servers=(--discovery-server "$SERVER")
  other_servers=(--discovery-server "$SERVER")
fi
ip netns exec "$NS_F" "$BIN" fusion "${common[@]}" "${other_servers[@]}" --interface "$FUS_ADDR" --duration 40 \
  >"$WORK/fusion.log" 2>&1 &
pids+=($!)
ip netns exec "$NS_E" "$BIN" echo "${common[@]}" "${other_servers[@]}" --interface "$ECHO_ADDR" --no-live --count 40 --duration 30 \
  --record "$WORK/echo.csv" >"$WORK/echo.log" 2>&1 &
echo_pid=$!
pids+=($echo_pid)
ip netns exec "$NS_I" "$BIN" imu "${common[@]}" "${imu_servers[@]}" --interface "$IMU_ADDR" --motion upper_limb --source quaternion \
  --loop --duration 35 >"$WORK/imu.log" 2>&1 &
pids+=($!)

wait "$echo_pid"; rc=$?
stop_children "${pids[@]}"; pids=()
sleep 0.5
stop_children "$capture_pid"; capture_pid=""
# Sent: any IPv4 multicast but IGMP. Listened: an IGMP membership report from one of our hosts
# (a socket joined a group; the bridge's own snooping queries come from elsewhere).
multicast=$(tcpdump -r "$WORK/multicast.pcap" -n 'not igmp' 2>/dev/null | wc -l)
joins=$(tcpdump -r "$WORK/multicast.pcap" -n 'igmp and src net 10.215.0.0/24' 2>/dev/null | wc -l)
if [ $rc -ne 0 ]; then
  echo "FAIL: echo exited $rc (discovery server: imu → fusion → echo across namespaces without multicast)"
  for f in server fusion echo imu tcpdump; do echo "--- $f.log"; tail -n 20 "$WORK/$f.log"; done
  exit 1
fi
if [ "$multicast" -ne 0 ] || [ "$joins" -ne 0 ]; then
  echo "FAIL: $multicast IPv4 multicast packet(s) sent, $joins multicast group join(s) by our hosts:"
  tcpdump -r "$WORK/multicast.pcap" -n -v | head -30; exit 1
fi
first=$(awk -F, -v start="$start_ns" 'NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next }
  { r = $col["receive_ns"]; if (m == "" || r < m) m = r } END { printf "%.0f", (m - start) / 1e6 }' "$WORK/echo.csv")
echo "PASS ($MODE server(s)): discovery server → imu → fusion → echo across five network namespaces without multicast" \
  "(0 multicast packets and 0 group joins captured); first skeleton ${first} ms after start"
tail -n 3 "$WORK/echo.log"
exit 0
