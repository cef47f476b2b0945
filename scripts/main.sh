#!/usr/bin/env bash
# Sets everything up and runs the main job on the shipped defaults: the seed paper's shear-wave
# scene (studies/seed-wave/shear-seed682.json), output in seed-wave-out/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh build
./build/src/ddem run studies/seed-wave/shear-seed682.json -o seed-wave-out
