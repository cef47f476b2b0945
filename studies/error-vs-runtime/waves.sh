#!/usr/bin/env bash
# Wave-velocity error against run time (issue: wave propagation, "Error against run time").
#
# Reproduces: for the seed-like strip at refinement 1, 2, 4 (682, 2728, 10912 discs in the same
#   16.5 mm strip) and dt = 0.2, 0.4, 0.8, 0.95 dt_cr, the shear-wave speed error of every
#   estimator against the strip's own continuum prediction, and the run's wall time.
# Run:    bash studies/error-vs-runtime/waves.sh   (after bash scripts/setup.sh; ~20 s)
# Writes: results/error-vs-runtime/waves.csv (provenance in its first line), waves.png.
set -euo pipefail
cd "$(dirname "$0")/../.."
./build/src/ddem wave-convergence -o results/error-vs-runtime/waves.csv
gnuplot -e "csv='results/error-vs-runtime/waves.csv'; png='results/error-vs-runtime/waves.png'" \
  studies/error-vs-runtime/waves.gp
echo "wrote results/error-vs-runtime/waves.png"
