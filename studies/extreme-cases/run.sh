#!/usr/bin/env bash
# The extreme-case sweep (issue: reliability): is every scene ddem accepts stable at its default
# safety, and is the critical step it reports never above the measured stability limit?
#
# Reproduces: for the standard DEM (kt/kn 0 to 100) and the DDEM (kt/kn 0 to 100, kn/Ep 0.1 to
#   1000, nu_p 0 and 0.49, every strain scheme), on a periodic hexagonal cell, a random periodic
#   packing and the seed strip: the measured largest stable dt over the reported dt_cr (bisection
#   to 0.1 %), runs at 0.999 dt_cr and at the default 0.8 dt_cr, each case classified; and
#   finite-amplitude shear pulses (1.3 % strain) on random strips at the default safety,
#   every strain scheme (ddem-strip-waves.json: nonlinear, which the linear step-map sweeps
#   cannot see), and block_jacobi across the stiff-coupling boundary (ddem-strip-coupling.json).
# Run:    bash studies/extreme-cases/run.sh   (after bash scripts/setup.sh; 10 min on 2 cores at 08492e7,
#         most of them the finite-amplitude wave studies, whose stiff runs take 1e5 steps).
#         Every study starts afresh (--fresh): a resumed journal would keep an older build's points.
# Writes: results/stability/extreme-cases.csv (one row per case, with its class) and
#         results/stability/extreme-cases.png; the study folders stay in build/studies/extreme-cases/.
set -euo pipefail
cd "$(dirname "$0")/../.."
mkdir -p build/studies/extreme-cases results/stability
for f in studies/extreme-cases/*.json; do
  name=$(basename "$f" .json)
  ./build/src/ddem study -q --fresh "$f" -o "build/studies/extreme-cases/$name" || [ $? -eq 5 ]
done
python3 studies/extreme-cases/classify.py build/studies/extreme-cases results/stability/extreme-cases.csv
gnuplot -e "csv='results/stability/extreme-cases.csv'; png='results/stability/extreme-cases.png'" \
  studies/extreme-cases/plot.gp
