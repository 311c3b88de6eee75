#!/usr/bin/env bash
# DDS-Security with one vendor, real processes on loopback (docs/security.md, issue 13 item 7).
# `security init` makes the enclaves; then, while an authorised imu -> fusion pipeline runs:
#  - the dashboard identity's echo receives skeletons (the authorised path works: the control
#    of every refusal below);
#  - no credentials, a certificate of another CA, a revoked certificate (the attacker's copy
#    without the CRL; control: a fusion without the CRL serves it) and an expired one receive 0
#    skeletons; without credentials or with the
#    other CA, `command` finds no fusion to talk to (its writer never matches: nothing
#    discovered);
#  - the dashboard identity may not write Command (refused: exit 1); the operator's is heard;
#  - tcpdump on lo (this domain's RTPS ports) holds none of a known sample's bytes (our subject
#    id next to a sensor id, as the IMU key is serialized) nor our topic names, while a run
#    without security, captured the same way, shows both (the capture and the patterns work).
# usage: security_test.sh <twistmocap> <fastdds|cyclone> <domain> <work dir>
set -u
BIN=$1; V=$2; D=$3; W=$4
export TWISTMOCAP_DDS=$V
SUBJ=1589648641   # 0x5EC01D01: a subject id whose bytes the capture searches for
rm -rf "$W"; mkdir -p "$W"
pids=()
cleanup() { for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null; done; wait 2>/dev/null; }
trap cleanup EXIT
fail() { echo "FAIL[$V]: $*"; exit 1; }
skeletons() { grep -o "echo summary: [0-9]* skeletons" "$1" | grep -o "[0-9][0-9]*" || echo 0; }

# --- enclaves ---------------------------------------------------------------------------------
E=$W/enc
"$BIN" security init "$E" --days 2 --roles imu,fusion,dashboard,operator --subjects viewer2=dashboard >"$W/init.log" 2>&1 || { cat "$W/init.log"; fail "security init"; }
for r in imu fusion dashboard operator viewer2; do
  for f in identity_ca.cert.pem cert.pem key.pem permissions_ca.cert.pem governance.p7s permissions.p7s; do
    [ -s "$E/$r/$f" ] || fail "enclave $r lacks $f"
  done
  openssl smime -verify -in "$E/$r/permissions.p7s" -CAfile "$E/$r/permissions_ca.cert.pem" -out /dev/null 2>/dev/null \
    || fail "$r/permissions.p7s does not verify against its permissions CA"
  openssl verify -CAfile "$E/$r/identity_ca.cert.pem" "$E/$r/cert.pem" >/dev/null || fail "$r/cert.pem does not verify"
done
subject=$(openssl x509 -in "$E/imu/cert.pem" -noout -subject -nameopt RFC2253)
[ "$subject" = "subject=CN=imu,O=twistmocap,C=DE" ] || fail "imu subject: $subject"
grep -q "<subject_name>CN=imu,O=twistmocap,C=DE</subject_name>" "$E/imu/permissions.xml" || fail "imu permissions subject"
# --days 2: the certificate ends 2 days (less the 10 minutes it is back-dated) from now.
end=$(date -d "$(openssl x509 -in "$E/imu/cert.pem" -noout -enddate | cut -d= -f2)" +%s)
left=$(( end - $(date +%s) ))
[ $left -gt $((2*86400 - 3600)) ] && [ $left -le $((2*86400)) ] || fail "--days 2 gave a certificate ending in $left s"
# An expired identity (valid one day in 2020), a revoked one, the attacker's copy of it without the CRL.
"$BIN" security init "$E" --subjects old=dashboard --valid-from 2020-01-01 --days 1 >/dev/null 2>&1 || fail "expired identity"
"$BIN" security revoke "$E" viewer2 >/dev/null 2>&1 || fail "security revoke"
[ -s "$E/fusion/crl.pem" ] || fail "revoke did not give the fusion's enclave the CRL"
cp -r "$E/viewer2" "$W/viewer2-stolen"; rm -f "$W/viewer2-stolen/crl.pem"
"$BIN" security init "$W/other" --roles dashboard,operator >/dev/null 2>&1 || fail "second CA"
# An incomplete enclave: one clear error naming the file, exit 2.
cp -r "$E/dashboard" "$W/incomplete"; rm "$W/incomplete/key.pem"
out=$("$BIN" echo --security "$W/incomplete" --domain "$D" --duration 1 2>&1); rc=$?
[ $rc -eq 2 ] && grep -q "key.pem" <<<"$out" || fail "incomplete enclave: exit $rc, $out"

# --- capture ----------------------------------------------------------------------------------
base=$((7400 + 250 * D))
capture=1
start_capture() {  # $1: pcap file; sets cap_pid
  tcpdump -i lo -n -U --immediate-mode -w "$1" "udp portrange $base-$((base + 249))" 2>"$1.err" & cap_pid=$!
  pids+=($cap_pid)
  for _ in $(seq 100); do grep -q "listening on" "$1.err" 2>/dev/null && return 0; sleep 0.1; done
  return 1
}
stop_capture() { kill -INT "$cap_pid" 2>/dev/null; wait "$cap_pid" 2>/dev/null; }
# "topics <n> keys <n> bytes <n>": discovery announcements of our endpoints that tshark's RTPS
# dissector can read (PID_TOPIC_NAME "twistmocap/…"; the authentication handshake carries the
# signed permissions document in the clear, as DDS-Security prescribes, so a plain byte search
# for topic names would find those), and occurrences of the sample key bytes (subject id, then a
# sensor id: the IMU sample's first 8 bytes, little endian as serialized, big endian as a key hash).
patterns() {
  local t=-1
  command -v tshark >/dev/null && t=$(tshark -r "$1" -Y 'rtps.param.topicName contains "twistmocap"' 2>/dev/null | wc -l)
  python3 - "$1" "$SUBJ" "$t" <<'PY'
import struct, sys
data = open(sys.argv[1], "rb").read()
subj = int(sys.argv[2])
keys = [struct.pack("<II", subj, s) for s in range(64)] + [struct.pack(">II", subj, s) for s in range(64)]
print("topics", sys.argv[3], "keys", sum(data.count(k) for k in keys), "bytes", len(data))
PY
}
command -v tcpdump >/dev/null && start_capture "$W/secure.pcap" || { capture=0; echo "SKIP[$V]: no capture on lo (not root?): wire checks skipped"; }

# --- the secure session -----------------------------------------------------------------------
"$BIN" fusion --security "$E/fusion" --domain "$D" --duration 40 --quiet >"$W/fusion.log" 2>&1 & pids+=($!)
"$BIN" imu --security "$E/imu" --domain "$D" --subject $SUBJ --motion upper_limb --source quaternion --loop \
  --duration 40 --quiet >"$W/imu.log" 2>&1 & pids+=($!)
obs=()
watch() {  # $1: name, $2: seconds, rest: echo options
  local n=$1 t=$2; shift 2
  "$BIN" echo --domain "$D" --duration "$t" --no-live "$@" >"$W/echo.$n" 2>&1 & obs+=($!)
}
# The capture holds only authorised participants (an unauthorised one announces its own
# endpoints in plaintext: that is not ours to judge): the dashboard's echo, the operator's command.
watch dashboard 9 --security "$E/dashboard"
"$BIN" command status --domain "$D" --timeout 10 --security "$E/operator" >"$W/cmd.operator" 2>&1; rc_op=$?
sleep 2
[ $capture -eq 1 ] && stop_capture
watch none 6
watch other 6 --security "$W/other/dashboard"
watch revoked 6 --security "$W/viewer2-stolen"
watch expired 6 --security "$E/old"
"$BIN" command status --domain "$D" --timeout 4 >"$W/cmd.none" 2>&1 & c_none=$!
"$BIN" command status --domain "$D" --timeout 4 --security "$W/other/operator" >"$W/cmd.other" 2>&1 & c_other=$!
"$BIN" command reset-calibration --domain "$D" --timeout 4 --security "$E/dashboard" >"$W/cmd.dashboard" 2>&1; rc_dash=$?
wait $c_none; rc_none=$?
wait $c_other; rc_other=$?
expired_rc=0
for i in "${!obs[@]}"; do wait "${obs[$i]}"; rc=$?; [ "$i" -eq 4 ] && expired_rc=$rc; done

n=$(skeletons "$W/echo.dashboard")
[ "$n" -gt 0 ] || { cat "$W/echo.dashboard" "$W/fusion.log" "$W/imu.log"; fail "the authorised dashboard got no skeleton"; }
for who in none other revoked; do
  m=$(skeletons "$W/echo.$who")
  [ "$m" -eq 0 ] || fail "$who received $m skeletons"
done
m=$(skeletons "$W/echo.expired")
[ "$m" -eq 0 ] || fail "the expired identity received $m skeletons"
[ $rc_none -eq 1 ] && grep -q "no fusion participant" "$W/cmd.none" || { cat "$W/cmd.none"; fail "command without credentials: exit $rc_none"; }
[ $rc_other -eq 1 ] && grep -q "no fusion participant" "$W/cmd.other" || { cat "$W/cmd.other"; fail "command with another CA: exit $rc_other"; }
[ $rc_dash -eq 1 ] && grep -qi "not permitted\|not allowed by security" "$W/cmd.dashboard" || { cat "$W/cmd.dashboard"; fail "the dashboard's command: exit $rc_dash"; }
[ $rc_op -eq 0 ] && grep -q "sent status" "$W/cmd.operator" || { cat "$W/cmd.operator"; fail "the operator's command: exit $rc_op"; }
echo "[$V] dashboard $n skeletons; none/other CA/revoked/expired 0 (expired echo exit $expired_rc); commands: none $rc_none, other CA $rc_other, dashboard $rc_dash (refused), operator $rc_op"
cleanup; pids=()

# --- the revocation's control: the same stolen identity, a fusion whose enclave lacks the CRL ---
cp -r "$E/fusion" "$W/fusion-no-crl"; rm "$W/fusion-no-crl/crl.pem"
"$BIN" fusion --security "$W/fusion-no-crl" --domain "$D" --duration 20 --quiet >/dev/null 2>&1 & pids+=($!)
"$BIN" imu --security "$E/imu" --domain "$D" --subject $SUBJ --motion upper_limb --source quaternion --loop \
  --duration 20 --quiet >/dev/null 2>&1 & pids+=($!)
"$BIN" echo --security "$W/viewer2-stolen" --domain "$D" --count 20 --duration 8 --no-live >"$W/echo.revoked-control" 2>&1
m=$(skeletons "$W/echo.revoked-control")
[ "$m" -gt 0 ] || fail "control: without the CRL the revoked identity should be served, got $m skeletons"
echo "[$V] revocation control: without the CRL the same identity got $m skeletons"
cleanup; pids=()

# --- wire: the secure capture against a plain one ----------------------------------------------
if [ $capture -eq 1 ]; then
  read -r _ st _ sk _ sb <<<"$(patterns "$W/secure.pcap")"
  [ "$sb" -gt 10000 ] || fail "the secure capture holds only $sb bytes: the capture is broken"
  [ "$st" -le 0 ] && [ "$sk" -eq 0 ] || fail "plaintext on the wire with security: $st announcements of our topics, $sk sample keys"
  start_capture "$W/plain.pcap" || fail "second capture"
  "$BIN" fusion --domain "$D" --duration 20 --quiet >/dev/null 2>&1 & pids+=($!)
  "$BIN" imu --domain "$D" --subject $SUBJ --motion upper_limb --source quaternion --duration 20 --quiet >/dev/null 2>&1 & pids+=($!)
  "$BIN" echo --domain "$D" --count 20 --duration 10 --no-live >"$W/echo.plain" 2>&1
  stop_capture
  read -r _ pt _ pk _ pb <<<"$(patterns "$W/plain.pcap")"
  [ "$pt" -ne 0 ] && [ "$pk" -gt 0 ] || fail "control without security: $pt announcements of our topics, $pk sample keys in $pb bytes"
  echo "[$V] wire: secure $sb bytes, $st announcements of our topics, $sk sample keys; plain $pb bytes, $pt announcements, $pk sample keys (-1: no tshark)"
fi
echo "PASS[$V]: DDS-Security"
