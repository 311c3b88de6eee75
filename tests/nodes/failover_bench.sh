#!/usr/bin/env bash
# Failover bench (not CI): N SIGKILLs of the primary fusion per vendor pair (default 20), each
# followed by a restart of the primary, and the distribution of kill → first standby skeleton
# at the reader (median, p90, max) per pair: fastdds->fastdds, cyclone->cyclone and both
# cross-vendor pairs (primary of one vendor, standby of the other; the reader of the other
# vendor than the standby; TWISTMOCAP_FAILOVER_READER=fastdds|cyclone for one reader vendor
# throughout, GTEST_FILTER to pick a standby vendor). Usage: failover_bench.sh [BUILD_DIR] [KILLS]
set -euo pipefail
build=${1:-build}
kills=${2:-20}
exe="$build/bin/nodes_failover_process_test"
[ -x "$exe" ] || { echo "failover_bench: build nodes_failover_process_test first ($exe)" >&2; exit 2; }
# Loopback only, the user's vendor config ignored (as in ctest).
export CYCLONEDDS_URI= TWISTMOCAP_DDS=
unset FASTRTPS_DEFAULT_PROFILES_FILE
TWISTMOCAP_FAILOVER_KILLS=$kills "$exe" | tee /dev/stderr | grep '^failover ' | sort
