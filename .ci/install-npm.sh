#!/usr/bin/env bash
# Installs the npm packages of the independent ROS 2 client (tests/ros2: @foxglove/rtps and the
# ROS 2 message decoder) and of the independent MCAP reader (@mcap/core with wasm zstd / lz4)
# exactly as locked in tests/ros2/package-lock.json. Needs node and npm:
# taken from the machine when present, else Debian's nodejs and npm packages. Idempotent.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  echo "install-npm: installing Debian packages nodejs npm"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends nodejs npm
fi
echo "install-npm: node $(node --version), npm $(npm --version): npm ci in tests/ros2"
npm ci --prefix tests/ros2 --no-audit --no-fund --loglevel=error
