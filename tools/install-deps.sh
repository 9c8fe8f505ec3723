#!/usr/bin/env bash
# Installs what hexcycle needs on Debian 12 (as root; does nothing when all is there):
# the build, the libraries, and the tools the tests and benchmarks compare against.
set -euo pipefail
need=(cmake ninja-build g++ nlohmann-json3-dev libspdlog-dev libcli11-dev doctest-dev zlib1g-dev
      gmsh python3-gmsh python3-meshio liblemon-dev)
missing=()
for p in "${need[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
