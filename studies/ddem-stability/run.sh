#!/usr/bin/env bash
# DDEM strain-coupling stability (design.md §3 item 4).
#
# Reproduces: the lagged scheme's critical kn/Ep, rho = (6/pi)(kn/Ep) max(bulk, (1+kt/kn)(1+nu_p)/2)
#   = 1 with bulk = 1 - nu_p (plane-stress particles) or (1 + nu_p)(1 - 2 nu_p) (plane strain),
#   and that block_jacobi and relaxed stay stable far beyond it.
# Run:    bash studies/ddem-stability/run.sh   (after bash scripts/setup.sh; ~30 s on 2 cores)
# Writes: results/stability/ddem-coupling/ (the study folder: table.csv, table.json with
#         provenance) and results/stability/ddem-coupling.png (by plot.gp beside this script).
set -euo pipefail
cd "$(dirname "$0")/../.."
./build/src/ddem study --fresh studies/ddem-stability/ddem-coupling.json -o results/stability/ddem-coupling
gnuplot -e "csv='results/stability/ddem-coupling/table.csv'; png='results/stability/ddem-coupling.png'" \
  studies/ddem-stability/plot.gp
