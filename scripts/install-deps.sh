#!/usr/bin/env bash
# Installs every Debian 12 package indoormap needs to build, test and benchmark, and the npm packages of the
# report viewer (web/, from its package-lock.json). Idempotent: when everything is present it does nothing;
# otherwise it runs apt-get update, then a non-interactive install, and `npm ci` in web/.
set -euo pipefail

PACKAGES=(
  # toolchain
  build-essential cmake ninja-build ccache pkg-config git
  # libraries (see docs/DESIGN.md §3)
  libeigen3-dev libtbb-dev libfmt-dev libspdlog-dev nlohmann-json3-dev libcli11-dev libnanoflann-dev
  libboost-graph-dev libpcl-dev libopenvdb-dev libembree-dev libcgal-dev libcairo2-dev libpng-dev liblzf-dev libyaml-cpp-dev libpugixml-dev
  libifcplusplus-dev  # IFC4 classes, STEP writer and reader (building.ifc)
  # tests and benchmarks (Chromium for the report page, GDAL and xmllint read our exports as QGIS would)
  libgtest-dev libgmock-dev libbenchmark-dev chromium libxml2-utils gdal-bin
  # the Python module (python/, docs/python.md), its tests and examples/notebook.py
  python3-dev pybind11-dev python3-numpy python3-pytest python3-matplotlib
  # indoormap batch: its driver runs the buildings on Dask distributed (batch/), tested with pytest
  python3-distributed
)

# report.html: three.js and its bundler come from npm. A machine's own Node.js (often not Debian's) is used
# when there is one; Debian's otherwise.
if ! command -v npm >/dev/null 2>&1; then PACKAGES+=(nodejs npm); fi

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
else
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  echo "install-deps: installing ${missing[*]}"
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

# npm packages of web/: reinstalled when the lock file is newer than the installed tree.
WEB="$(cd "$(dirname "$0")/.." && pwd)/web"
if [ ! -f "$WEB/node_modules/.package-lock.json" ] || [ "$WEB/package-lock.json" -nt "$WEB/node_modules/.package-lock.json" ]; then
  echo "install-deps: npm ci in web/"
  (cd "$WEB" && npm ci --no-audit --no-fund --loglevel=error)
else
  echo "install-deps: web/node_modules up to date"
fi
