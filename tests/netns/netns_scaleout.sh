#!/usr/bin/env bash
# Scale-out test (docs/scale-out.md): two fusion participants share 20 subjects by DDS
# partition, and one reader sees them all. Five network namespaces ("machines") on a bridge in
# a sixth: the 20 IMU processes (subjects 1-10 in partition ward-a, 11-20 in ward-b), fusion A
# (source id 1, --partition ward-a), fusion B (source id 2, --partition ward-b) and the echo.
# The fusions are given no subject list: the partition alone decides what reaches them. Pass:
# every subject's skeletons reach the echo, each subject from exactly one source id — 1 for
# subjects 1-10, 2 for 11-20. Discovery: subnet (multicast on each namespace's veth).
# Addresses exist only inside these namespaces (10.214.0.0/24) and everything is removed on exit.
#
# usage: netns_scaleout.sh <twistmocap binary> <imu vendor> <fusion A vendor> <fusion B vendor>
#                          <echo vendor> <domain>
# Prints the time from the first process start to the subjects' first skeletons at the echo,
# and from each subject's own IMU process start (20 starts on 2 cores take seconds).
# exit 0 pass, 1 fail, 77 skipped (not root / no netns support).
set -u
BIN=$1; V_IMU=$2; V_FA=$3; V_FB=$4; V_ECHO=$5; DOMAIN=$6
[ "$(id -u)" -eq 0 ] || { echo "SKIP: needs root for ip netns"; exit 77; }
command -v ip >/dev/null || { echo "SKIP: iproute2 missing"; exit 77; }

SUBJECTS=20
tag="ts$$"
NS_S="${tag}s"; NS_I="${tag}i"; NS_A="${tag}a"; NS_B="${tag}b"; NS_E="${tag}e"
WORK=$(mktemp -d)
source "$(dirname "$0")/stop_children.sh"
pids=()
cleanup() {
  stop_children "${pids[@]}"
  for ns in "$NS_I" "$NS_A" "$NS_B" "$NS_E" "$NS_S"; do ip netns del "$ns" 2>/dev/null; done
  rm -rf "$WORK"
}
trap cleanup EXIT

ip netns add "$NS_S" || { echo "SKIP: ip netns add failed"; exit 77; }
ip -n "$NS_S" link add br0 type bridge
ip -n "$NS_S" link set br0 up
ip -n "$NS_S" link set lo up
n=1
for ns in "$NS_I" "$NS_A" "$NS_B" "$NS_E"; do
  ip netns add "$ns"
  ip -n "$ns" link set lo up
  ip link add "v${tag}${n}" netns "$ns" type veth peer name "p${n}" netns "$NS_S"
  ip -n "$ns" link set "v${tag}${n}" name eth1
  ip -n "$ns" addr add "10.214.0.${n}/24" dev eth1
  ip -n "$ns" link set eth1 up
  ip -n "$ns" route add 224.0.0.0/4 dev eth1
  ip -n "$NS_S" link set "p${n}" master br0
  ip -n "$NS_S" link set "p${n}" up
  n=$((n + 1))
done
IMU_ADDR=10.214.0.1; FA_ADDR=10.214.0.2; FB_ADDR=10.214.0.3; ECHO_ADDR=10.214.0.4

start_ns=$(date +%s%N)
ip netns exec "$NS_A" "$BIN" fusion --dds "$V_FA" --domain "$DOMAIN" --discovery subnet --interface "$FA_ADDR" \
  --source-id 1 --partition ward-a --duration 60 >"$WORK/fusion_a.log" 2>&1 &
pids+=($!)
ip netns exec "$NS_B" "$BIN" fusion --dds "$V_FB" --domain "$DOMAIN" --discovery subnet --interface "$FB_ADDR" \
  --source-id 2 --partition ward-b --duration 60 >"$WORK/fusion_b.log" 2>&1 &
pids+=($!)
ip netns exec "$NS_E" "$BIN" echo --dds "$V_ECHO" --domain "$DOMAIN" --discovery subnet --interface "$ECHO_ADDR" \
  --no-live --duration 25 --record "$WORK/echo.csv" >"$WORK/echo.log" 2>&1 &
echo_pid=$!
pids+=($echo_pid)
# One process per subject (true quaternions: the partition is under test, not the filter).
for s in $(seq 1 $SUBJECTS); do
  if [ "$s" -le $((SUBJECTS / 2)) ]; then part=ward-a; else part=ward-b; fi
  echo "$s $(date +%s%N)" >>"$WORK/imu_start"
  ip netns exec "$NS_I" "$BIN" imu --dds "$V_IMU" --domain "$DOMAIN" --discovery subnet --interface "$IMU_ADDR" \
    --subject "$s" --partition "$part" --motion upper_limb --source quaternion --loop --duration 40 --quiet \
    >"$WORK/imu_$s.log" 2>&1 &
  pids+=($!)
done

wait "$echo_pid"; rc=$?
dump() { for f in fusion_a fusion_b echo imu_1 imu_20; do echo "--- $f.log"; tail -n 15 "$WORK/$f.log"; done; }
if [ ! -s "$WORK/echo.csv" ]; then
  echo "FAIL: echo exited $rc without a CSV ($V_IMU imu → $V_FA/$V_FB fusions → $V_ECHO echo)"; dump; exit 1
fi
# subject → its source ids, its skeleton count and its first receive stamp.
verdict=$(awk -F, -v subjects="$SUBJECTS" -v start="$start_ns" -v starts="$WORK/imu_start" '
  BEGIN { while ((getline line < starts) > 0) { split(line, f, " "); imu_start[f[1]] = f[2] } }
  NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next }
  {
    s = $col["subject_id"]; src = $col["source_id"]; r = $col["receive_ns"]
    n[s]++; seen[s "," src] = 1
    if (!(s in first) || r < first[s]) first[s] = r
  }
  END {
    bad = 0; worst = 0; best = -1
    for (s = 1; s <= subjects; ++s) {
      want = (s <= subjects / 2) ? 1 : 2; other = 3 - want
      if (!(s in n) || n[s] < 40) { printf "subject %d: %d skeletons (want >= 40)\n", s, n[s]; bad = 1; continue }
      if (!((s "," want) in seen)) { printf "subject %d: nothing from source %d\n", s, want; bad = 1 }
      if ((s "," other) in seen) { printf "subject %d: also from source %d\n", s, other; bad = 1 }
      t = (first[s] - start) / 1e6
      if (t > worst) worst = t
      if (best < 0 || t < best) best = t
      own = (first[s] - imu_start[s]) / 1e6
      if (own > own_worst) own_worst = own
      own_sum += own
    }
    for (k in seen) { split(k, p, ","); if (p[1] < 1 || p[1] > subjects) { printf "unknown subject %s\n", p[1]; bad = 1 } }
    printf "first skeleton after the first process started: earliest subject %.0f ms, last %.0f ms\n", best, worst
    printf "first skeleton after its own IMU process started: mean %.0f ms, worst %.0f ms\n", own_sum / subjects, own_worst
    exit bad
  }' "$WORK/echo.csv")
ok=$?
echo "$verdict"
if [ $ok -ne 0 ]; then
  echo "FAIL: $V_IMU imu → $V_FA/$V_FB fusions → $V_ECHO echo: subjects not each from exactly their own fusion"
  dump; exit 1
fi
rows=$(($(wc -l <"$WORK/echo.csv") - 1))
echo "PASS: $SUBJECTS subjects, $rows skeletons, subjects 1-10 only from source 1 (ward-a), 11-20 only from source 2" \
  "(ward-b): $V_IMU imu → $V_FA/$V_FB fusions → $V_ECHO echo across five network namespaces"
exit 0
