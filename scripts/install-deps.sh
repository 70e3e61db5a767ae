#!/usr/bin/env bash
# Installs every Debian 12 package indoormap needs to build, test and benchmark. Idempotent: when all
# packages are present it does nothing; otherwise it runs apt-get update, then a non-interactive install.
set -euo pipefail

PACKAGES=(
  # toolchain
  build-essential cmake ninja-build ccache pkg-config git
  # libraries (see docs/DESIGN.md §3)
  libeigen3-dev libtbb-dev libfmt-dev libspdlog-dev nlohmann-json3-dev libcli11-dev libnanoflann-dev
  libboost-graph-dev libpcl-dev libopenvdb-dev libembree-dev libcgal-dev libcairo2-dev liblzf-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install-deps: installing ${missing[*]}"
$SUDO apt-get update -q
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
