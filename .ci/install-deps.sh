#!/usr/bin/env bash
# Installs the Debian 12 packages that twistmocap's build, tests and demo need.
# Idempotent; runs as root (CI) or through sudo.
set -euo pipefail
PKGS=(
  build-essential cmake ninja-build pkg-config ccache
  libeigen3-dev libyaml-cpp-dev libcli11-dev libhdf5-dev nlohmann-json3-dev libfmt-dev
  libzstd-dev liblz4-dev
  libwebsocketpp-dev libasio-dev
  libgtest-dev libgmock-dev libbenchmark-dev liborocos-kdl-dev libtinyxml2-dev liburdfdom-dev
  libfastrtps-dev libfastcdr-dev fastddsgen default-jre-headless fastdds-tools
  cyclonedds-dev cyclonedds-tools
  clang libclang-rt-14-dev
  iproute2
  tcpdump tshark openssl
  chromium
)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PKGS[@]} packages present"
  exit 0
fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
echo "install-deps: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
