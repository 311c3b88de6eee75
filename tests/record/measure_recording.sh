#!/usr/bin/env bash
# Recording throughput and file size (docs/recording.md "Throughput and size"); a measurement,
# not a test. For each compression: `record` while N `imu` processes (one subject each, 15 sensors
# at 40 Hz, true quaternions of the full_body protocol, first tick 3 s ahead so that discovery is
# over) publish and a fusion fuses them, for S seconds; prints samples/s recorded,
# samples lost (published − recorded, and gaps inside the streams) and MB per subject-minute.
# usage: [COMPRESSIONS="zstd lz4 none"] [SOURCE=quaternion|raw] [RECORDER_DDS=vendor] \
#        measure_recording.sh <twistmocap> <domain> <subjects> <seconds> [vendor]
set -u
BIN=$1; D=$2; N=$3; S=$4; V=${5:-fastdds}
W=$(mktemp -d); trap 'kill $(jobs -p) 2>/dev/null; rm -rf "$W"' EXIT
for C in ${COMPRESSIONS:-zstd lz4 none}; do
  "$BIN" fusion --domain "$D" --dds "$V" >"$W/fusion.log" 2>&1 & F=$!
  "$BIN" record --domain "$D" --dds "${RECORDER_DDS:-$V}" --out "$W/$C.mcap" --compression "$C" >"$W/record.log" 2>&1 & R=$!
  E=$(( ($(date +%s%N) / 25000000 + 120) * 25000000 ))
  imus=()
  for k in $(seq 1 "$N"); do
    "$BIN" imu --domain "$D" --dds "$V" --subject "$k" --source "${SOURCE:-quaternion}" --motion full_body --loop --duration "$S" \
      --epoch-ns "$E" --wait-for-readers 2 >"$W/imu$k.log" 2>&1 & imus+=($!)
  done
  wait "${imus[@]}"
  kill -TERM $F; wait $F 2>/dev/null
  kill -TERM $R; wait $R 2>/dev/null
  pub="$(cat "$W"/imu*.log | sed -n 's/^twistmocap imu: \([0-9]*\) samples published.*/\1/p' | paste -sd+ | bc) $S"
  rec=$(sed -n 's/^  twistmocap\/imu  *received *\([0-9]*\) *written *\([0-9]*\) *sequence gaps \([0-9]*\) (\([0-9]*\) missing).*/\2 \3 \4/p' "$W/record.log")
  sk=$(sed -n 's/^  twistmocap\/skeleton  *received *\([0-9]*\).*/\1/p' "$W/record.log")
  hw=$(sed -n 's/.*queue high water \([0-9]*\).*/\1/p' "$W/record.log")
  size=$(stat -c %s "$W/$C.mcap")
  fus=$(sed -n 's/^twistmocap fusion: \([0-9]*\) samples received.*/\1/p' "$W/fusion.log")
  echo "  (the fusion received ${fus:-?} of the published samples)"
  read -r p_n p_s <<<"$pub"; read -r r_n gaps missing <<<"$rec"
  awk -v c="$C" -v n="$N" -v pn="$p_n" -v ps="$p_s" -v rn="$r_n" -v g="$gaps" -v m="$missing" -v sk="$sk" -v sz="$size" -v hw="$hw" 'BEGIN {
    printf "%-5s %2d subjects: published %d in %.1f s, recorded %d (%.0f samples/s), lost %d (gaps %d, %d missing inside), skeletons %d, queue high water %s, file %.2f MB = %.2f MB per subject-minute\n",
      c, n, pn, ps, rn, rn / ps, pn - rn, g, m, sk, hw, sz / 1e6, sz / 1e6 / n / (ps / 60) }'
done
