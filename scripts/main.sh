#!/usr/bin/env bash
# Sets everything up and runs the main job on the shipped defaults: ddem-calibrate on the
# sandstone-like target (studies/targets/sandstone.json: E 20 GPa, nu 0.2 plane strain,
# rho 2300 kg/m^3) from the shipped tables (results/tables/), verification by direct simulation
# included; output in calibrate-sandstone/ (calibrated.json, scene.json ready for ddem run).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh build -DDDEM_BUILD_TESTS=OFF  # the test suite is scripts/test.sh's
./build/src/ddem-calibrate studies/targets/sandstone.json -o calibrate-sandstone
