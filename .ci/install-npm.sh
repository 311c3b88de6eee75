#!/usr/bin/env bash
# Installs, exactly as locked in each package-lock.json: the dashboard page's packages (src/web/app:
# three, uPlot, the Foxglove protocol client, esbuild — bundled into the binary at build time), the
# browser tests' (tests/dashboard: playwright-core driving Debian's chromium), and the independent
# ROS 2 client (tests/ros2: @foxglove/rtps and the ROS 2 message decoder) with the independent MCAP
# reader (@mcap/core with wasm zstd / lz4). Needs node and npm:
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
for dir in src/web/app tests/dashboard tests/ros2; do
  echo "install-npm: node $(node --version), npm $(npm --version): npm ci in $dir"
  # No browser download: the tests use /usr/bin/chromium (Debian).
  PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --prefix "$dir" --no-audit --no-fund --loglevel=error
done
