#!/usr/bin/env bash
# Installs ddem's build dependencies (Debian 12 packages) and builds it.
# Usage: bash scripts/setup.sh [BUILD_DIR] [extra cmake args...]   (default build dir: build)
set -euo pipefail
cd "$(dirname "$0")/.."
packages=(g++ cmake make git libeigen3-dev libnlopt-cxx-dev nlohmann-json3-dev libcli11-dev catch2 libssl-dev
          libsuitesparse-dev libmetis-dev libopenblas0-pthread  # the static solver: CHOLMOD, METIS, its BLAS
          libopenmpi-dev openmpi-bin
          gnuplot-nox python3 python3-jsonschema
          lammps)  # the LAMMPS export test (ddem export lammps)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q
  apt-get install -y -q --no-install-recommends "${missing[@]}"
fi
build=${1:-build}
shift || true
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DDDEM_WITH_MPI=ON "$@"
cmake --build "$build" -j"$(nproc)"
