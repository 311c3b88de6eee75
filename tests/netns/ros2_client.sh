#!/usr/bin/env bash
# An independent ROS 2 implementation (tests/ros2/ros2_listen.mjs: @foxglove/rtps +
# @foxglove/rosmsg2-serialization from npm) discovers and decodes what a participant of ours
# publishes. The client announces itself by multicast only, so everything runs in a network
# namespace this script creates: only its loopback exists there, with multicast on and the
# multicast route on it — nothing can reach the host's interfaces. Removed on exit.
#
# usage: ros2_client.sh <twistmocap binary> <vendor> <domain> imu
#          `twistmocap imu` publishes twistmocap/imu; check_imu.mjs checks the decoded values.
#        ros2_client.sh <twistmocap binary> <vendor> <domain> fixture <fixture binary> <latched> <expect> [client option...]
#          ros2_fixture_publisher publishes rt/tf, rt/tf_static, rt/test/joint_states and
#          rt/test/robot_description; check_fixture.mjs compares with what it wrote.
#          <latched>: republish (latched topics rewritten every second) | once (written once
#          before the client starts: only transient local can deliver them to it);
#          <expect>: present | absent — what the latched topics must do (absent: a known limit);
#          client options go to ros2_listen.mjs (e.g. --library-acknack).
#        ros2_client.sh <twistmocap binary> <vendor> <domain> demo [demo option...]
#          `twistmocap demo --ros2` runs; check_demo.mjs checks subject 1's tf, tf_static,
#          joint_states and robot_description against `twistmocap urdf --prefix twistmocap/subject1/`.
# exit 0 pass, 1 fail, 77 skipped (not root / no netns support / no node).
set -u
BIN=$1; VENDOR=$2; DOMAIN=$3; MODE=$4
HERE=$(cd "$(dirname "$0")" && pwd)
CLIENT_DIR=$(cd "$HERE/../ros2" && pwd)
[ "$(id -u)" -eq 0 ] || { echo "SKIP: needs root for ip netns"; exit 77; }
command -v ip >/dev/null || { echo "SKIP: iproute2 missing"; exit 77; }
command -v node >/dev/null || { echo "SKIP: node missing (.ci/install-npm.sh installs it)"; exit 77; }
[ -d "$CLIENT_DIR/node_modules/@foxglove/rtps" ] ||
  { echo "FAIL: npm packages missing: run .ci/install-npm.sh (npm ci in tests/ros2)"; exit 1; }
case "$VENDOR" in
  fastdds) RTPS_VENDOR=FastRTPSFastDDS ;;
  cyclone) RTPS_VENDOR=EclipseCycloneDDS ;;
  *) echo "FAIL: unknown vendor $VENDOR"; exit 1 ;;
esac

NS="tmros2$$"
WORK=$(mktemp -d)
source "$(dirname "$0")/stop_children.sh"
pids=()
cleanup() {
  stop_children "${pids[@]}"
  exec 3<&- 2>/dev/null
  ip netns del "$NS" 2>/dev/null
  rm -rf "$WORK"
}
trap cleanup EXIT

ip netns add "$NS" || { echo "SKIP: ip netns add failed"; exit 77; }
ip -n "$NS" link set lo up
ip -n "$NS" link set lo multicast on
ip -n "$NS" route add 224.0.0.0/4 dev lo
in_ns() { ip netns exec "$NS" "$@"; }

# Our participants: multicast discovery on the namespace's loopback. Cyclone selects lo by
# name with multicast allowed (its default refuses multicast on loopback); a user
# configuration that sets <Interfaces> replaces ours (src/backends/cyclone/participant.cpp).
export CYCLONEDDS_URI='<CycloneDDS><Domain Id="any"><General><Interfaces><NetworkInterface name="lo" multicast="true"/></Interfaces></General></Domain></CycloneDDS>'
unset FASTRTPS_DEFAULT_PROFILES_FILE TWISTMOCAP_DDS
OURS=(--dds "$VENDOR" --domain "$DOMAIN" --discovery subnet --interface 127.0.0.1)
LISTEN=(node "$CLIENT_DIR/ros2_listen.mjs" --domain "$DOMAIN" --out "$WORK/client.jsonl")

show_logs() {
  for f in "$WORK"/*.log; do echo "--- $(basename "$f")"; tail -n 20 "$f"; done
  [ -f "$WORK/client.jsonl" ] && grep '"event":"decode_error"' "$WORK/client.jsonl" | head -n 3
}

case "$MODE" in
  imu)
    in_ns "$BIN" imu "${OURS[@]}" --source quaternion --loop --duration 60 --quiet >"$WORK/publisher.log" 2>&1 &
    pids+=($!)
    in_ns "${LISTEN[@]}" --topic "twistmocap/imu:twistmocap::msg::ImuSample:best_effort-volatile-4:300" \
      --duration 40 2>"$WORK/client.log"; rc=$?
    if [ $rc -ne 0 ]; then echo "FAIL: client exited $rc ($VENDOR publisher)"; show_logs; exit 1; fi
    node "$CLIENT_DIR/check_imu.mjs" "$WORK/client.jsonl" "$RTPS_VENDOR" 300 || { show_logs; exit 1; }
    ;;
  fixture)
    FIXTURE=$5; LATCHED=$6; EXPECT=$7; CLIENT_OPTIONS=("${@:8}")
    case "$LATCHED" in
      republish) period=1000 ;;
      once) period=0 ;;
      *) echo "FAIL: latched mode $LATCHED"; exit 1 ;;
    esac
    # The fixture prints "ready" once the latched topics are written: the client starts after it.
    mkfifo "$WORK/ready"
    in_ns "$FIXTURE" "${OURS[@]}" --expected "$WORK/expected.jsonl" --duration 60 \
      --latched-period-ms "$period" >"$WORK/ready" 2>"$WORK/publisher.log" &
    pids+=($!)
    exec 3<"$WORK/ready"
    if ! read -r -t 20 -u 3 line || [ "$line" != ready ]; then
      echo "FAIL: fixture publisher not ready"; show_logs; exit 1
    fi
    counts="rt/tf:tf2_msgs/msg/TFMessage:reliable-volatile-100:60"
    counts+=" rt/test/joint_states:sensor_msgs/msg/JointState:reliable-volatile-10:60"
    if [ "$EXPECT" = present ]; then latched_count=1; wait_s=30; else latched_count=1000000; wait_s=8; fi
    # Absent: the client listens a fixed time (there is nothing to wait for) and must see none.
    topics=()
    for t in $counts "rt/tf_static:tf2_msgs/msg/TFMessage:reliable-transient_local-1:$latched_count" \
             "rt/test/robot_description:std_msgs/msg/String:reliable-transient_local-1:$latched_count"; do
      topics+=(--topic "$t")
    done
    in_ns "${LISTEN[@]}" "${CLIENT_OPTIONS[@]}" "${topics[@]}" --duration "$wait_s" 2>"$WORK/client.log"; rc=$?
    # Absent: the client is short of the (unreachable) latched count by design: exit 1 is expected.
    if [ $rc -ne 0 ] && ! { [ "$EXPECT" = absent ] && [ $rc -eq 1 ]; }; then
      echo "FAIL: client exited $rc ($VENDOR fixture, latched $LATCHED)"; show_logs; exit 1
    fi
    kill -TERM "${pids[0]}"; wait "${pids[0]}"; pids=()
    node "$CLIENT_DIR/check_fixture.mjs" "$WORK/client.jsonl" "$WORK/expected.jsonl" "$RTPS_VENDOR" 60 \
      --latched "$EXPECT" || { show_logs; exit 1; }
    ;;
  demo)
    "$BIN" urdf --prefix twistmocap/subject1/ --out "$WORK/human.urdf" -q || { echo "FAIL: twistmocap urdf"; exit 1; }
    ns=rt/twistmocap/subject1/
    # (Under the asan preset the Fast DDS variant is excluded: with the demo's processes slowed
    # by ASan the client discovered none of its writers in most runs, whatever the start order;
    # the same writers under ASan are checked by nodes_ros2_bridge_dds_test and the fixture
    # tests here.)
    in_ns "$BIN" demo --ros2 "${OURS[@]}" --quiet "${@:5}" >"$WORK/publisher.log" 2>&1 &
    pids+=($!)
    in_ns "${LISTEN[@]}" --topic "rt/tf:tf2_msgs/msg/TFMessage:reliable-volatile-100:100" \
      --topic "${ns}joint_states:sensor_msgs/msg/JointState:reliable-volatile-10:100" \
      --topic "${ns}robot_description:std_msgs/msg/String:reliable-transient_local-1:1" \
      --topic "rt/tf_static:tf2_msgs/msg/TFMessage:reliable-transient_local-1:1" \
      --duration 60 2>"$WORK/client.log"; rc=$?
    if [ $rc -ne 0 ]; then echo "FAIL: client exited $rc ($VENDOR demo)"; show_logs; exit 1; fi
    node "$CLIENT_DIR/check_demo.mjs" "$WORK/client.jsonl" "$WORK/human.urdf" twistmocap/subject1/ "$ns" 100 ||
      { show_logs; exit 1; }
    ;;
  *) echo "FAIL: unknown mode $MODE"; exit 1 ;;
esac
echo "PASS: $VENDOR → independent ROS 2 client ($MODE) in network namespace $NS"
exit 0
